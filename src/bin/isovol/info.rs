//! `isovol info`.

use std::path::PathBuf;

use clap::Args;
use isovol::Result;
use isovol::mesh::io::read_mesh;
use isovol::mesh::validate;

#[derive(Args)]
pub struct InfoArgs {
    /// Mesh file (.glb .gltf .obj .stl .ply .off).
    pub mesh: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: InfoArgs) -> Result<()> {
    let mesh = read_mesh(&args.mesh)?;
    let v = validate(&mesh);
    let bounds = mesh.bounds();
    if args.json {
        let mut value = serde_json::to_value(&v).unwrap_or_default();
        value["file"] = args.mesh.display().to_string().into();
        if let Some((lo, hi)) = bounds {
            value["bounds"] = serde_json::json!({"min": lo.to_array(), "max": hi.to_array()});
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
        return Ok(());
    }
    println!("{}", args.mesh.display());
    println!("  vertices              {}", v.vertices);
    println!("  faces                 {}", v.faces);
    println!("  edges                 {}", v.edges);
    println!("  boundary edges        {}", v.boundary_edges);
    println!("  non-manifold edges    {}", v.non_manifold_edges);
    println!("  inconsistent edges    {}", v.inconsistent_edges);
    println!("  degenerate faces      {}", v.degenerate_faces);
    println!("  non-finite vertices   {}", v.non_finite_vertices);
    println!("  unreferenced vertices {}", v.unreferenced_vertices);
    println!("  shells                {}", v.shells);
    if let Some((lo, hi)) = bounds {
        println!(
            "  bounds                {:?} .. {:?}",
            lo.to_array(),
            hi.to_array()
        );
    }
    match v.signed_volume {
        Some(vol) => println!("  signed volume         {vol:.12e}"),
        None => println!("  signed volume         (undefined: non-finite coordinates)"),
    }
    if v.closed && v.signed_volume.is_some_and(|vol| vol < 0.0) {
        println!("  note                  negative volume: the faces point inward");
    }
    println!(
        "  closed                {}",
        if v.closed {
            "yes: volume preservation available"
        } else {
            "no: plain FFD only (volume preservation needs a closed, oriented mesh)"
        }
    );
    Ok(())
}
