//! Resource limits: named bounds on everything in the input that nests or grows, and the memory
//! limit a render's estimate (`render::memory_estimate`) is checked against before
//! anything large is allocated. The bottom layer: every reader and the renderer import it.
//!
//! Nothing here has scene syntax of its own: the limits bound what scene files and render settings
//! may ask for, and each refusal names the limit and its value. The command line's `--max-memory`
//! (bytes, with an optional `K`, `M`, `G` or `T` suffix) replaces [`default_max_memory`], which is
//! [`MEMORY_FRACTION`] of the physical memory in `/proc/meminfo` (or [`FALLBACK_MAX_MEMORY`] where
//! that cannot be read).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// Deepest chain of native scene files including one another.
pub const MAX_INCLUDE_DEPTH: usize = 64;
/// Deepest YAML/JSON nesting the native loader parses (CSG trees, groups and lists all nest in it,
/// so this also bounds CSG and group nesting within one file).
pub const MAX_YAML_DEPTH: usize = 200;
/// Deepest chain of definitions placing instances of other definitions.
pub const MAX_DEFINITION_DEPTH: usize = 64;
/// Most instances nested definitions may expand into at the top level.
pub const MAX_PLACED_INSTANCES: u64 = 1 << 24;
/// Deepest ray tree (the eye ray is depth 1): the integrator recurses once per level.
pub const MAX_RAY_DEPTH: u32 = 1000;
/// Deepest nesting of parentheses, calls and unary operators in an isosurface expression.
pub const MAX_EXPRESSION_NESTING: usize = 200;
/// Most pixels an image may have, in every reader and front end (a 32k x 32k image is about
/// 12 GiB of float RGB).
pub const MAX_PIXELS: u64 = 1 << 30;
/// Share of physical memory a render may plan to use by default: numerator, denominator.
pub const MEMORY_FRACTION: (u64, u64) = (3, 4);
/// The default memory limit where the physical memory cannot be read.
pub const FALLBACK_MAX_MEMORY: u64 = 4 << 30;

/// A request over a limit; the message names the limit and its value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LimitError {
    #[error("max depth {value} exceeds the ray depth limit MAX_RAY_DEPTH = {MAX_RAY_DEPTH}")]
    RayDepth { value: u32 },
    #[error("{width} x {height} is too many pixels: the limit MAX_PIXELS is {MAX_PIXELS}")]
    Pixels { width: u32, height: u32 },
    #[error(
        "the render would need about {} ({}), over the memory limit of {} (--max-memory{}); lower the resolution, the AOVs or the geometry, or raise --max-memory",
        format_bytes(*needed),
        estimate_parts,
        format_bytes(*limit),
        if *from_physical { ", default: 3/4 of physical memory" } else { "" }
    )]
    Memory {
        needed: u64,
        limit: u64,
        /// Where the bytes go, e.g. "image 12 GiB, geometry 1 MiB".
        estimate_parts: String,
        from_physical: bool,
    },
}

/// 0: not set, use the default.
static MAX_MEMORY: AtomicU64 = AtomicU64::new(0);

/// Sets the memory limit renders are checked against (the command line's `--max-memory`); `None`
/// goes back to [`default_max_memory`].
pub fn set_max_memory(bytes: Option<u64>) {
    MAX_MEMORY.store(bytes.map_or(0, |b| b.max(1)), Ordering::Relaxed);
}

/// Whether the memory limit is the default one (no `--max-memory`), for the refusal's message.
pub fn max_memory_is_default() -> bool {
    MAX_MEMORY.load(Ordering::Relaxed) == 0
}

/// The memory limit renders are checked against.
pub fn max_memory() -> u64 {
    match MAX_MEMORY.load(Ordering::Relaxed) {
        0 => default_max_memory(),
        set => set,
    }
}

/// [`MEMORY_FRACTION`] of the physical memory, or [`FALLBACK_MAX_MEMORY`] where it is unknown.
pub fn default_max_memory() -> u64 {
    static DEFAULT: OnceLock<u64> = OnceLock::new();
    *DEFAULT.get_or_init(|| {
        let total = std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|text| physical_memory_from_meminfo(&text));
        fraction_of(total)
    })
}

fn fraction_of(total: Option<u64>) -> u64 {
    let (numerator, denominator) = MEMORY_FRACTION;
    total.map_or(FALLBACK_MAX_MEMORY, |t| t / denominator * numerator)
}

/// Physical memory in bytes from the text of `/proc/meminfo` (its `MemTotal:` line, in kB).
pub fn physical_memory_from_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line["MemTotal:".len()..].split_whitespace();
    let value: u64 = words.next()?.parse().ok()?;
    let unit = match words.next() {
        Some("kB") | Some("KB") | Some("kb") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(unit).filter(|&b| b > 0)
}

/// Parses a byte count such as `8G`, `512M`, `1.5G` or `1000000` (binary multiples).
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (number, multiplier) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                'B' => 0,
                _ => return Err(format!("unknown unit `{c}` in `{text}`: use K, M, G or T")),
            };
            (&t[..i], (1u64 << shift) as f64)
        }
        _ => (t, 1.0),
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a byte count such as 8G or 512M"))?;
    let bytes = value * multiplier;
    if !(bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("`{text}` is not a positive byte count"));
    }
    Ok(bytes as u64)
}

/// Bytes in binary units with one decimal, e.g. `1.5 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_total_is_read_in_kibibytes() {
        let text = "MemTotal:       16318412 kB\nMemFree:         1234 kB\n";
        assert_eq!(physical_memory_from_meminfo(text), Some(16318412 * 1024));
        assert_eq!(physical_memory_from_meminfo("MemFree: 1 kB\n"), None);
        assert_eq!(physical_memory_from_meminfo("MemTotal: lots kB\n"), None);
        assert_eq!(physical_memory_from_meminfo("MemTotal: 0 kB\n"), None);
        // 3/4 of 16 GiB, and the fallback when unknown.
        assert_eq!(fraction_of(Some(16 << 30)), 12 << 30);
        assert_eq!(fraction_of(None), FALLBACK_MAX_MEMORY);
    }

    #[test]
    fn the_default_limit_is_below_physical_memory() {
        let limit = default_max_memory();
        assert!(limit > 0);
        if let Some(total) = std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|t| physical_memory_from_meminfo(&t))
        {
            assert!(limit < total && limit >= total / 2, "{limit} of {total}");
        }
    }

    #[test]
    fn byte_counts_parse_with_binary_suffixes() {
        assert_eq!(parse_bytes("1000"), Ok(1000));
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("512m"), Ok(512 << 20));
        assert_eq!(parse_bytes("1.5K"), Ok(1536));
        assert_eq!(parse_bytes("2T"), Ok(2 << 40));
        for bad in ["", "G", "-1G", "0", "8X", "nanG", "1e30T"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
        assert_eq!(format_bytes(512), "512 bytes");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
    }
}
