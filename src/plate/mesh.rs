//! Triangle mesh of the deflected film for a 3D surface view.

use crate::field::Field2;

/// Vertices and triangles of a height-field surface.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SurfaceMesh {
    /// `(x, y, z_scale · ξ)` per vertex, in the field's length unit; the
    /// logger converts to f32.
    pub positions: Vec<[f64; 3]>,
    /// Counter-clockwise (seen from +z) vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Mesh of `xi` sampled every `stride` grid points (`stride ≥ 1`), two
/// triangles per quad, not wrapped periodically. Vertex `(a, b)` of the
/// sampled `na × nb` lattice has index `b · na + a`.
pub fn surface_mesh(xi: &Field2, stride: usize, z_scale: f64) -> SurfaceMesh {
    let s = stride.max(1);
    let (na, nb) = (xi.nx.div_ceil(s), xi.ny.div_ceil(s));
    let mut positions = Vec::with_capacity(na * nb);
    for b in 0..nb {
        for a in 0..na {
            let (i, j) = (a * s, b * s);
            positions.push([i as f64 * xi.dx, j as f64 * xi.dx, z_scale * xi.get(i, j)]);
        }
    }
    SurfaceMesh { positions, triangles: surface_triangles(xi.nx, xi.ny, s) }
}

/// The triangles of [`surface_mesh`] on an `nx × ny` field at `stride`
/// (they depend on the grid only, so a recording logs them once).
pub fn surface_triangles(nx: usize, ny: usize, stride: usize) -> Vec<[u32; 3]> {
    let s = stride.max(1);
    let (na, nb) = (nx.div_ceil(s), ny.div_ceil(s));
    let mut triangles = Vec::with_capacity(2 * na.saturating_sub(1) * nb.saturating_sub(1));
    for b in 0..nb.saturating_sub(1) {
        for a in 0..na.saturating_sub(1) {
            let v00 = (b * na + a) as u32;
            let v10 = v00 + 1;
            let v01 = v00 + na as u32;
            let v11 = v01 + 1;
            triangles.push([v00, v10, v11]);
            triangles.push([v00, v11, v01]);
        }
    }
    triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_counts_orientation_and_heights() {
        let f = Field2::from_fn(8, 8, 0.5, |i, j| (i + 10 * j) as f64);
        let m = surface_mesh(&f, 2, 2.0);
        assert_eq!(m.positions.len(), 16);
        assert_eq!(m.triangles.len(), 2 * 3 * 3);
        // vertex (a=1, b=2) is grid (2, 4): x = 1, y = 2, z = 2·(2 + 40).
        assert_eq!(m.positions[2 * 4 + 1], [1.0, 2.0, 84.0]);
        for t in &m.triangles {
            let p: Vec<_> = t.iter().map(|&k| m.positions[k as usize]).collect();
            let cross = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
            assert!(cross > 0.0, "triangle not counter-clockwise");
        }
    }
}
