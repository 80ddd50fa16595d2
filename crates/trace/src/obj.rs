//! Loading triangle meshes from Wavefront OBJ files (via tobj): each object's faces with their
//! OBJ material name and object name. Quads get uv (0,0) (1,0) (1,1) (0,1) at their corners
//! so textures map onto each face; polygons are fanned into triangles.

use crate::TraceError;
use crate::math::Vec3;
use std::cell::RefCell;
use std::path::{Path, PathBuf};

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

/// A loaded OBJ: its faces and the material libraries (`mtllib`) it read.
#[derive(Clone, Debug)]
pub struct LoadedObj {
    /// Every face, as triangles.
    pub triangles: Vec<ObjTriangle>,
    /// The MTL files read (relative `mtllib` names resolved against the OBJ's directory).
    pub material_files: Vec<PathBuf>,
}

/// Reads every face of `path` as triangles. The OBJ and each `mtllib` it names are read
/// through `sharp_io`'s bounded reader (regular files only, at most the mesh limit), so a
/// device, a FIFO or a huge file is an error naming it, not a hang or an exhausted memory.
pub fn load_obj(path: &Path) -> Result<LoadedObj, TraceError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let bytes = sharp_io::read_bounded(path, sharp_io::InputKind::Mesh)
        .map_err(|e| TraceError::Scene(e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let material_files = RefCell::new(Vec::new());
    let mtl_error: RefCell<Option<String>> = RefCell::new(None);
    let load_mtl = |name: &Path| -> tobj::MTLLoadResult {
        let p = dir.join(name);
        material_files.borrow_mut().push(p.clone());
        match sharp_io::read_bounded(&p, sharp_io::InputKind::Mesh) {
            Ok(mtl) => tobj::load_mtl_buf(&mut std::io::Cursor::new(mtl)),
            Err(e) => {
                mtl_error.borrow_mut().get_or_insert(e.to_string());
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    };
    let (models, materials) = tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &opts, load_mtl)
        .map_err(|e| TraceError::Scene(format!("{}: cannot read OBJ: {e}", path.display())))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(TraceError::Scene(format!(
            "{}: material library: {e}",
            path.display()
        )));
    }
    let material_files = material_files.into_inner();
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
    Ok(LoadedObj {
        triangles: out,
        material_files,
    })
}
