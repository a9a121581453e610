//! Exact ray statistics: per-thread counters, summed at the end (never estimated).

use std::fmt::Write as _;
use std::ops::AddAssign;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayStats {
    pub eye_rays: u64,
    pub eye_hits: u64,
    pub reflection_rays: u64,
    pub refraction_rays: u64,
    pub shadow_rays: u64,
    /// Ray/primitive intersection tests, all ray kinds.
    pub intersection_tests: u64,
    /// Of those, the ones that found a hit in the ray's range.
    pub intersection_hits: u64,
    pub bvh_nodes_visited: u64,
    /// Pixels whose value came out NaN or infinite (replaced by black).
    pub nonfinite_pixels: u64,
}

impl AddAssign for RayStats {
    fn add_assign(&mut self, o: RayStats) {
        self.eye_rays += o.eye_rays;
        self.eye_hits += o.eye_hits;
        self.reflection_rays += o.reflection_rays;
        self.refraction_rays += o.refraction_rays;
        self.shadow_rays += o.shadow_rays;
        self.intersection_tests += o.intersection_tests;
        self.intersection_hits += o.intersection_hits;
        self.bvh_nodes_visited += o.bvh_nodes_visited;
        self.nonfinite_pixels += o.nonfinite_pixels;
    }
}

/// Everything reported about a render: ray counts, sizes and timings.
#[derive(Clone, Debug, Default)]
pub struct RenderReport {
    pub rays: RayStats,
    pub primitives: u64,
    pub bvh_nodes: u64,
    pub threads: u64,
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub max_depth: u32,
    pub parse_seconds: f64,
    /// The BVH build, and the film where it is made beside a small scene's build.
    pub build_seconds: f64,
    /// The tiles, and making the film where the build did not.
    pub render_seconds: f64,
    pub write_seconds: f64,
}

impl RenderReport {
    fn fields(&self) -> Vec<(&'static str, String)> {
        let r = &self.rays;
        vec![
            ("eye_rays", r.eye_rays.to_string()),
            ("eye_hits", r.eye_hits.to_string()),
            ("reflection_rays", r.reflection_rays.to_string()),
            ("refraction_rays", r.refraction_rays.to_string()),
            ("shadow_rays", r.shadow_rays.to_string()),
            (
                "total_rays",
                (r.eye_rays + r.reflection_rays + r.refraction_rays + r.shadow_rays).to_string(),
            ),
            ("intersection_tests", r.intersection_tests.to_string()),
            ("intersection_hits", r.intersection_hits.to_string()),
            ("bvh_nodes_visited", r.bvh_nodes_visited.to_string()),
            ("nonfinite_pixels", r.nonfinite_pixels.to_string()),
            ("primitives", self.primitives.to_string()),
            ("bvh_nodes", self.bvh_nodes.to_string()),
            ("threads", self.threads.to_string()),
            ("width", self.width.to_string()),
            ("height", self.height.to_string()),
            ("spp", self.spp.to_string()),
            ("max_depth", self.max_depth.to_string()),
            ("parse_seconds", format!("{:.6}", self.parse_seconds)),
            ("build_seconds", format!("{:.6}", self.build_seconds)),
            ("render_seconds", format!("{:.6}", self.render_seconds)),
            ("write_seconds", format!("{:.6}", self.write_seconds)),
        ]
    }

    /// One flat JSON object.
    pub fn to_json(&self) -> String {
        let mut s = String::from("{\n");
        let fields = self.fields();
        for (i, (k, v)) in fields.iter().enumerate() {
            let _ = writeln!(
                s,
                "  \"{k}\": {v}{}",
                if i + 1 < fields.len() { "," } else { "" }
            );
        }
        s.push('}');
        s.push('\n');
        s
    }

    /// Human-readable summary.
    pub fn to_text(&self) -> String {
        let r = &self.rays;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "image        {} x {}, {} spp, depth {}, {} threads",
            self.width, self.height, self.spp, self.max_depth, self.threads
        );
        let _ = writeln!(
            s,
            "scene        {} primitives, {} BVH nodes",
            self.primitives, self.bvh_nodes
        );
        let _ = writeln!(
            s,
            "time         parse {:.3} s, build {:.3} s, render {:.3} s, write {:.3} s",
            self.parse_seconds, self.build_seconds, self.render_seconds, self.write_seconds
        );
        let _ = writeln!(s, "eye rays     {} ({} hit)", r.eye_rays, r.eye_hits);
        let _ = writeln!(s, "reflection   {}", r.reflection_rays);
        let _ = writeln!(s, "refraction   {}", r.refraction_rays);
        let _ = writeln!(s, "shadow       {}", r.shadow_rays);
        let _ = writeln!(
            s,
            "tests        {} intersection tests ({} hit), {} BVH nodes visited",
            r.intersection_tests, r.intersection_hits, r.bvh_nodes_visited
        );
        if r.nonfinite_pixels > 0 {
            let _ = writeln!(s, "WARNING      {} non-finite pixels", r.nonfinite_pixels);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_is_flat_and_has_the_required_keys() {
        let report = RenderReport {
            width: 3,
            height: 2,
            rays: RayStats {
                eye_rays: 6,
                ..Default::default()
            },
            ..Default::default()
        };
        let json = report.to_json();
        for key in [
            "eye_rays",
            "eye_hits",
            "reflection_rays",
            "refraction_rays",
            "shadow_rays",
            "intersection_tests",
            "primitives",
            "bvh_nodes",
            "threads",
            "width",
            "height",
            "parse_seconds",
            "build_seconds",
            "render_seconds",
        ] {
            assert!(json.contains(&format!("\"{key}\": ")), "{key} missing");
        }
        assert!(json.contains("\"eye_rays\": 6,"));
        assert!(json.trim_end().ends_with('}') && !json.contains("{\n  {"));
    }
}
