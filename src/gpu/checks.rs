//! What the GPU pipeline refuses: at set-up, what the device cannot hold (before anything is
//! allocated); per frame, a degenerate system (the status the kernels write) and a result that
//! misses its own invariants — volume, drags, finiteness — measured in f64 from the read-back
//! positions, so no inaccurate f32 frame is ever returned.

use glam::DVec3;

use super::layout::{CHUNK, MAX_DRAGS, MAX_ORDER, State};
use super::setup::Plan;
use crate::corrector::{Correction, relative_error};
use crate::mesh::TriMesh;
use crate::{Axis, DegenerateKind, Error, Result};

/// A GPU frame whose volume, measured in f64 from its positions, misses the reference by more
/// than this (relative) is refused with [`Error::GpuInaccurate`]. f32 frames reach ~1e-7.
pub const GPU_VOLUME_TOLERANCE: f64 = 1e-5;
/// A GPU frame whose drag misses its target by more than this fraction of the mesh diagonal
/// plus the drag's length is refused with [`Error::GpuInaccurate`] (the CPU's bound, 1e-8,
/// scaled for f32; f32 frames reach ~1e-7).
pub const GPU_DRAG_TOLERANCE: f64 = 1e-5;

/// Refuses, before anything is allocated, what the device cannot hold: a per-axis order past
/// the chunk kernel's workgroup memory, a buffer past the binding limit, a dispatch past the
/// 2-D grid.
pub(super) fn check_limits(device: &wgpu::Device, plan: &Plan, nodes: usize) -> Result<()> {
    if let Some(&o) = plan.orders.iter().find(|&&o| o > MAX_ORDER) {
        return Err(Error::GpuLimit {
            what: "weights per lattice axis (degree + 1)".into(),
            needed: o as u64,
            limit: MAX_ORDER as u64,
        });
    }
    let limits = device.limits();
    let max_binding = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    let vertices = plan.rest32.len();
    for (what, bytes) in [
        (
            "vertex positions (16 bytes per vertex)",
            16 * vertices as u64,
        ),
        (
            "vertex weights (4 bytes per weight)",
            4 * plan.weights.len() as u64,
        ),
        (
            "triangles (12 bytes per face)",
            4 * plan.triangles.len() as u64,
        ),
        (
            "α partials (4 bytes per chunk and node)",
            4 * (plan.vol_base + plan.chunks.len()) as u64,
        ),
        (
            "drag rows (4 bytes per node and drag)",
            4 * (MAX_DRAGS * nodes) as u64,
        ),
    ] {
        if bytes > max_binding {
            return Err(Error::GpuLimit {
                what: format!("{what}, max_storage_buffer_binding_size"),
                needed: bytes,
                limit: max_binding,
            });
        }
    }
    // Dispatches run on a 2-D grid of at most max² workgroups.
    let max_groups = u64::from(limits.max_compute_workgroups_per_dimension);
    let widest = [
        vertices.div_ceil(CHUNK),
        plan.chunks.len(),
        nodes.div_ceil(CHUNK),
        plan.scratch_len().div_ceil(CHUNK),
    ]
    .into_iter()
    .max()
    .unwrap_or(0) as u64;
    if widest > max_groups * max_groups {
        return Err(Error::GpuLimit {
            what: "workgroups per dispatch, max_compute_workgroups_per_dimension squared".into(),
            needed: widest,
            limit: max_groups * max_groups,
        });
    }
    Ok(())
}

/// Never return a frame that fails its own invariants: f32 rounding on an unlucky input, a
/// driver bug or a broken kernel shows up here, measured in f64 from the positions.
pub(super) fn check_frame(
    mesh: &TriMesh,
    positions: &[DVec3],
    correction: &Correction,
    reference: f64,
) -> Result<CheckedFrame> {
    let corrected_volume = crate::mesh::signed_volume(positions, &mesh.triangles, mesh.centroid());
    let relative_error = relative_error(corrected_volume, reference);
    let non_finite = positions.iter().filter(|p| !p.is_finite()).count();
    if non_finite > 0 {
        return Err(Error::GpuInaccurate {
            what: "non-finite positions".into(),
            measured: non_finite as f64,
            bound: 0.0,
        });
    }
    check_volume(correction, "relative volume error", relative_error)?;
    let diagonal = mesh.bounds().map_or(0.0, |(lo, hi)| lo.distance(hi));
    let mut constraint_residual: f64 = 0.0;
    for (k, c) in correction.constraints.iter().enumerate() {
        let p = c.source.position(mesh, positions)?;
        let residual = p.distance(c.target);
        let scale = diagonal + c.source.position(mesh, &mesh.positions)?.distance(c.target);
        let slack = 64.0 * f64::from(f32::EPSILON) * c.target.abs().max_element();
        if residual.is_nan() || residual > GPU_DRAG_TOLERANCE * scale + slack {
            return Err(Error::GpuInaccurate {
                what: format!("drag {k} residual (over the diagonal plus the drag's length)"),
                measured: residual / scale.max(f64::MIN_POSITIVE),
                bound: GPU_DRAG_TOLERANCE,
            });
        }
        constraint_residual = constraint_residual.max(residual);
    }
    Ok(CheckedFrame {
        corrected_volume,
        relative_error,
        constraint_residual,
    })
}

/// What [`check_frame`] measured in f64 from the read-back positions.
pub(super) struct CheckedFrame {
    pub(super) corrected_volume: f64,
    pub(super) relative_error: f64,
    pub(super) constraint_residual: f64,
}

/// Refuses a frame whose volume (`what`, measured either way) misses the reference by more
/// than [`GPU_VOLUME_TOLERANCE`] when the correction keeps the volume.
pub(super) fn check_volume(correction: &Correction, what: &str, relative_error: f64) -> Result<()> {
    if !correction.axes.is_empty()
        && (relative_error.is_nan() || relative_error > GPU_VOLUME_TOLERANCE)
    {
        return Err(Error::GpuInaccurate {
            what: what.into(),
            measured: relative_error,
            bound: GPU_VOLUME_TOLERANCE,
        });
    }
    Ok(())
}

/// The frame state's status as an error: a pass found no volume gradient, an unreachable drag
/// or dependent rows (the same [`DegenerateKind`]s as the CPU).
pub(super) fn degenerate_status(state: &State, passes: &[(Axis, bool)]) -> Result<()> {
    if state.status == 0 {
        return Ok(());
    }
    let pass = state.status_pass as usize;
    let axis = passes.get(pass).map(|p| p.0).unwrap_or(Axis::U);
    let volume = passes.get(pass).is_some_and(|p| p.1);
    let row = state.status_row as usize;
    let kind = match state.status {
        1 => DegenerateKind::ZeroVolumeGradient,
        2 => DegenerateKind::UnreachableConstraint {
            constraint: row - usize::from(volume),
        },
        _ => DegenerateKind::DependentConstraints {
            row: row + usize::from(!volume),
        },
    };
    Err(Error::Degenerate { axis, kind })
}
