//! Prints the shape of the binary BVH built for a scene: depth, leaf sizes, SAH cost, build time.
//! Usage: cargo run --release --example bvh_shape -- SCENE.nff
use lucent::accel::Bvh;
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
    let bounds: Vec<_> = loaded
        .scene
        .shapes
        .iter()
        .filter(|s| s.is_bounded())
        .map(|s| s.bounds())
        .collect();
    let start = Instant::now();
    let bvh = Bvh::build(&bounds);
    let seconds = start.elapsed().as_secs_f64();
    let (mut max_depth, mut max_leaf, mut leaves, mut depth_sum) = (0, 0, 0, 0);
    let mut stack = vec![(0usize, 0usize)];
    while let Some((i, d)) = stack.pop() {
        let n = &bvh.nodes[i];
        if n.count > 0 {
            leaves += 1;
            depth_sum += d;
            max_depth = max_depth.max(d);
            max_leaf = max_leaf.max(n.count);
        } else {
            stack.push((n.first as usize, d + 1));
            stack.push((n.first as usize + 1, d + 1));
        }
    }
    println!(
        "{} items, {} nodes, {leaves} leaves, depth max {max_depth} mean {:.1}, largest leaf {max_leaf}, SAH {:.2}, build {:.3} s",
        bounds.len(),
        bvh.nodes.len(),
        depth_sum as f64 / leaves as f64,
        bvh.sah_cost(),
        seconds
    );
}
