//! Loading triangle meshes from Wavefront OBJ files (via tobj): each object's faces with their
//! OBJ material name and object name. Quads get uv (0,0) (1,0) (1,1) (0,1) at their corners
//! so textures map onto each face; polygons are fanned into triangles.

use crate::TraceError;
use crate::math::Vec3;
use std::path::Path;

/// One polygon face as loaded.
#[derive(Clone, Debug)]
pub struct ObjTriangle {
    /// Vertices.
    pub p: [Vec3; 3],
    /// Texture coordinates.
    pub uv: [[f32; 2]; 3],
    /// OBJ object (`o`) name.
    pub object: String,
    /// OBJ material (`usemtl`) name, empty if none.
    pub material: String,
}

/// Reads every face of `path` as triangles.
pub fn load_obj(path: &Path) -> Result<Vec<ObjTriangle>, TraceError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) = tobj::load_obj(path, &opts)
        .map_err(|e| TraceError::Scene(format!("{}: cannot read OBJ: {e}", path.display())))?;
    let materials = materials.unwrap_or_default();
    let mut out = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let material = mesh
            .material_id
            .and_then(|i| materials.get(i))
            .map(|m| m.name.clone())
            .unwrap_or_default();
        let vertex = |i: u32| -> Result<Vec3, TraceError> {
            let i = i as usize * 3;
            match mesh.positions.get(i..i + 3) {
                Some(p) => Ok(Vec3::new(p[0], p[1], p[2])),
                None => Err(TraceError::Scene(format!(
                    "{}: object '{}': vertex index out of range",
                    path.display(),
                    model.name
                ))),
            }
        };
        let arities: Vec<u32> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.clone()
        };
        let mut at = 0usize;
        for &k in &arities {
            let k = k as usize;
            let Some(face) = mesh.indices.get(at..at + k) else {
                return Err(TraceError::Scene(format!(
                    "{}: object '{}': truncated face list",
                    path.display(),
                    model.name
                )));
            };
            at += k;
            if k < 3 {
                continue;
            }
            let quad_uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
            let uv_of = |j: usize| if k == 4 { quad_uv[j] } else { [0.0, 0.0] };
            for j in 1..k - 1 {
                let p = [vertex(face[0])?, vertex(face[j])?, vertex(face[j + 1])?];
                // Degenerate triangles carry no area and would give NaN normals.
                if (p[1] - p[0]).cross(p[2] - p[0]).length() <= 0.0 {
                    continue;
                }
                out.push(ObjTriangle {
                    p,
                    uv: [uv_of(0), uv_of(j), uv_of(j + 1)],
                    object: model.name.clone(),
                    material: material.clone(),
                });
            }
        }
    }
    if out.is_empty() {
        return Err(TraceError::Scene(format!("{}: no faces", path.display())));
    }
    Ok(out)
}
