//! Prints the shape of the four-wide BVH built for a scene's bounded shapes (the tree renders
//! walk, with the shapes' test costs): depth, leaf sizes, SAH cost, build time.
//! Usage: cargo run --release --example bvh_shape -- SCENE.nff
use lucent::accel::Bvh4;
use std::time::Instant;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: bvh_shape SCENE");
        std::process::exit(2);
    };
    let loaded = match lucent::format::load(std::path::Path::new(&path)) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let items: Vec<_> = loaded
        .scene
        .shapes
        .iter()
        .filter(|s| s.is_bounded() && s.bounds().is_finite())
        .map(|s| (s.bounds(), s.test_cost()))
        .collect();
    let start = Instant::now();
    let bvh = Bvh4::build_with_costs(items.len(), |i| items[i]);
    let seconds = start.elapsed().as_secs_f64();
    let (mut max_depth, mut max_leaf, mut leaves, mut depth_sum) = (0, 0, 0, 0);
    let mut stack = vec![(0usize, 1usize)];
    while let Some((i, d)) = stack.pop() {
        let Some(node) = bvh.nodes.get(i) else {
            break;
        };
        for c in 0..4 {
            if node.leaves & (1 << c) != 0 {
                leaves += 1;
                depth_sum += d;
                max_depth = max_depth.max(d);
                max_leaf = max_leaf.max(node.count[c]);
            } else if node.inner & (1 << c) != 0 {
                stack.push((node.child[c] as usize, d + 1));
            }
        }
    }
    println!(
        "{} items, {} four-wide nodes, {leaves} leaves, depth max {max_depth} mean {:.1}, largest leaf {max_leaf}, SAH {:.2}, build {:.3} s",
        items.len(),
        bvh.nodes.len(),
        depth_sum as f64 / leaves.max(1) as f64,
        bvh.sah_cost(),
        seconds
    );
}
