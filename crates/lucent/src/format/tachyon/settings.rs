//! The scene-wide Tachyon blocks: CAMERA (projection, zoom, aspect ratio, antialiasing, ray
//! depth and frame), SHADER_MODE with its options, and FOG.

use super::build::{CameraSpec, ProjectionKind, State};
use super::fields::Parser;
use super::fields::Token;
use super::LoadError;
use crate::background::Fog;
use crate::light::Shadows;

pub(super) fn camera(p: &mut Parser, token: Token) -> Result<CameraSpec, LoadError> {
    let mut first = p.word("PROJECTION or ZOOM")?;
    let mut projection = ProjectionKind::Perspective;
    if first.is("PROJECTION") {
        let kind = p.word("a projection")?;
        if kind.is("PERSPECTIVE") {
        } else if kind.is("ORTHOGRAPHIC") {
            projection = ProjectionKind::Orthographic;
        } else if kind.is("PERSPECTIVE_DOF") {
            let focal = p.word("FOCALLENGTH")?;
            if !(focal.is("FOCALLENGTH") || focal.is("FOCALDIST")) {
                return Err(p.error(
                    Some(focal),
                    format!("expected FOCALLENGTH, found '{}'", focal.text),
                ));
            }
            let focal_length = p.number("focal length")?;
            let aperture = p.keyed_number("APERTURE")?;
            projection = ProjectionKind::DepthOfField {
                focal_length,
                aperture,
            };
        } else {
            return Err(p.error(
                Some(kind),
                format!(
                    "expected PERSPECTIVE, ORTHOGRAPHIC or PERSPECTIVE_DOF, found '{}'",
                    kind.text
                ),
            ));
        }
        first = p.word("ZOOM")?;
    }
    if !first.is("ZOOM") {
        return Err(p.error(
            Some(first),
            format!("expected ZOOM, found '{}'", first.text),
        ));
    }
    let zoom = p.number("zoom")?;
    let aspect_ratio = p.keyed_number("ASPECTRATIO")?;
    p.keyword("ANTIALIASING")?;
    let antialiasing = p.integer("antialiasing samples", 0, 1 << 16)? as u32;
    p.keyword("RAYDEPTH")?;
    let ray_depth = p.integer("ray depth", 0, 1 << 16)? as u32;
    let center = p.keyed_vector("CENTER")?;
    let view_direction = p.keyed_vector("VIEWDIR")?;
    let up = p.keyed_vector("UPDIR")?;
    let end = p.word("END_CAMERA")?;
    if end.is("FRUSTUM") {
        return Err(p.error(
            Some(end),
            "a CAMERA FRUSTUM is not supported: expected END_CAMERA".into(),
        ));
    }
    if !end.is("END_CAMERA") {
        return Err(p.error(
            Some(end),
            format!("expected END_CAMERA, found '{}'", end.text),
        ));
    }
    Ok(CameraSpec {
        projection,
        zoom,
        aspect_ratio,
        antialiasing,
        ray_depth,
        center,
        view_direction,
        up,
        line: token.line,
    })
}

/// `SHADER_MODE FULL|MEDIUM|LOW|LOWEST` and its options up to `END_SHADER_MODE`.
pub(super) fn shader_mode(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    let mode = p.word("FULL, MEDIUM, LOW or LOWEST")?;
    state.shadows = if mode.is("FULL") {
        Shadows::Filtered
    } else if mode.is("MEDIUM") || mode.is("LOW") || mode.is("LOWEST") {
        Shadows::None
    } else {
        return Err(p.error(
            Some(mode),
            format!(
                "expected FULL, MEDIUM, LOW or LOWEST, found '{}'",
                mode.text
            ),
        ));
    };
    loop {
        let option = p.word("END_SHADER_MODE")?;
        if option.is("END_SHADER_MODE") {
            return Ok(());
        } else if option.is("SHADOW_FILTER_ON") || option.is("TRANS_ORIG") {
        } else if option.is("SHADOW_FILTER_OFF") {
            state.warn_once(
                p.path,
                option.line,
                "SHADOW_FILTER_OFF: transparent surfaces still filter shadows",
            );
        } else if option.is("TRANS_MAX_SURFACES") {
            p.integer("the number of transparent surfaces", 0, i64::MAX)?;
            state.warn_once(p.path, option.line, "TRANS_MAX_SURFACES is not applied");
        } else if option.is("TRANS_RASTER3D") || option.is("TRANS_VMD") {
            // Every VMD file says so: a warning only where a surface is transparent.
            state.transparency_mode = Some(option.line);
        } else if option.is("FOG_VMD") {
            state.fog_vmd = Some(option.line);
        } else if option.is("AMBIENT_OCCLUSION") {
            let color = p.keyed_vector("AMBIENT_COLOR")?;
            let rescale = p.keyed_number("RESCALE_DIRECT")?;
            p.keyword("SAMPLES")?;
            let samples = p.integer("ambient occlusion samples", 0, 1 << 20)? as u32;
            state.occlusion = Some((color, rescale, samples));
        } else {
            return Err(p.error(Some(option), format!("unknown shader mode option '{}': expected END_SHADER_MODE, SHADOW_FILTER_ON, SHADOW_FILTER_OFF, TRANS_MAX_SURFACES, TRANS_ORIG, TRANS_RASTER3D, TRANS_VMD, FOG_VMD or AMBIENT_OCCLUSION", option.text)));
        }
    }
}

/// `FOG LINEAR|EXP|EXP2|OFF START s END e DENSITY d COLOR r g b`.
pub(super) fn fog(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    let mode = p.word("LINEAR, EXP, EXP2 or OFF")?;
    if !(mode.is("LINEAR") || mode.is("EXP") || mode.is("EXP2") || mode.is("OFF")) {
        return Err(p.error(
            Some(mode),
            format!("expected LINEAR, EXP, EXP2 or OFF, found '{}'", mode.text),
        ));
    }
    let start = p.keyed_number("START")?;
    let end = p.keyed_number("END")?;
    let density = p.keyed_number("DENSITY")?;
    let color = p.color()?;
    state.fog = if mode.is("LINEAR") {
        if end > start {
            Fog::Linear { color, start, end }
        } else {
            state.warn(
                p.path,
                mode.line,
                format!("linear fog with END {end} not beyond START {start} ignored"),
            );
            Fog::None
        }
    } else if mode.is("OFF") || density <= 0.0 {
        Fog::None
    } else {
        if mode.is("EXP2") {
            state.warn(
                p.path,
                mode.line,
                "EXP2 fog exp(-(d t)^2) is rendered as EXP fog exp(-d t)".into(),
            );
        }
        if start != 0.0 {
            state.warn(
                p.path,
                mode.line,
                format!("exponential fog from START {start}: rendered from the eye (START 0)"),
            );
        }
        Fog::Exponential {
            color,
            distance: 1.0 / density,
        }
    };
    Ok(())
}
