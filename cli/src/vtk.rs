//! VTK (legacy) export of a wheel body for ParaView: elements as vertices with their radius
//! and displacement, beams as lines. Coordinates in mm, displacement in um.

use std::path::Path;

use grinding_contact::body::{Body, DOFS_PER_ELEMENT};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, ElementType, IOBuffer, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
};

/// Writes `body` (and, if given, its displacement field, 6 per element) to `path`.
pub fn write_body(path: &Path, body: &Body, displacement: Option<&[f64]>) -> Result<(), String> {
    let n = body.len();
    let points: Vec<f64> = body.positions.iter().flat_map(|p| [p.x * 1e3, p.y * 1e3, p.z * 1e3]).collect();
    let mut vertices = Vec::with_capacity(2 * n + 3 * body.beams.len());
    for i in 0..n {
        vertices.extend([1u64, i as u64]);
    }
    for beam in &body.beams {
        vertices.extend([2u64, beam.a as u64, beam.b as u64]);
    }
    let mut types = vec![CellType::Vertex; n];
    types.extend(std::iter::repeat_n(CellType::Line, body.beams.len()));
    let radius_um: Vec<f64> = body.radii.iter().map(|r| r * 1e6).collect();
    let clamped: Vec<f64> = body.clamped.iter().map(|&c| if c { 1.0 } else { 0.0 }).collect();
    let mut point_data = vec![
        Attribute::scalars("radius_um", 1).with_data(IOBuffer::F64(radius_um)),
        Attribute::scalars("clamped", 1).with_data(IOBuffer::F64(clamped)),
    ];
    if let Some(u) = displacement {
        let moved: Vec<f64> = (0..n)
            .flat_map(|i| {
                let k = DOFS_PER_ELEMENT * i;
                [u[k] * 1e6, u[k + 1] * 1e6, u[k + 2] * 1e6]
            })
            .collect();
        point_data.push(Attribute::DataArray(vtkio::model::DataArray {
            name: "displacement_um".into(),
            elem: ElementType::Vectors,
            data: IOBuffer::F64(moved),
        }));
    }
    let vtk = Vtk {
        version: Version::new((4, 2)),
        title: "GrindingContact wheel body (mm)".into(),
        byte_order: ByteOrder::BigEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells: Cells {
                cell_verts: VertexNumbers::Legacy {
                    num_cells: (n + body.beams.len()) as u32,
                    vertices: vertices.iter().map(|&v| v as u32).collect(),
                },
                types,
            },
            data: Attributes { point: point_data, cell: Vec::new() },
        }),
    };
    vtk.export_be(path).map_err(|e| format!("{}: {e}", path.display()))
}
