use lucent::accel::Accel;
use lucent::stats::RayStats;
use lucent::shape::Shape;
#[test]
fn scratch() {
    for name in ["tree", "rings", "lattice", "gears", "balls"] {
    let scene = lucent::format::load(std::path::Path::new(&format!("/work/shared/scenes/spd/{name}.nff"))).unwrap().scene;
    let accel = Accel::build(&scene.shapes);
    let (mut n, mut bad, mut worst) = (0, 0, 0.0f32);
    let mut outside = 0;
    for y in 0..256 { for x in 0..256 {
        let ray = scene.camera.ray(x as f32 * 2.0 + 1.0, y as f32 * 2.0 + 1.0, 512, 512);
        let Some(h) = accel.intersect_brute_force(&ray) else { continue };
        let s = &accel.shapes[h.primitive as usize];
        if let Shape::Cone(c) = s {
            n += 1;
            let p = ray.at(h.t);
            let l = p - c.base; let z = l.dot(c.axis); let radial = (l - c.axis * z).length();
            let r = c.base_radius + (c.apex_radius - c.base_radius) / c.height * z;
            let e = (radial - r).abs() / r;
            worst = worst.max(e);
            if e > 0.05 { bad += 1; }
            let b = s.bounds(); let pad = b.extent().max_element() * 1e-3;
            if !lucent::geometry::Aabb::new(b.min - pad, b.max + pad).contains(p) { outside += 1; }
        }
        let _ = RayStats::default();
    }}
    println!("{name}: {n} cone hits by camera rays, {bad} off the surface by >5% of the radius, {outside} outside bounds, worst {worst}");
    }
}
