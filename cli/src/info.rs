//! `isovol info`.

use std::path::PathBuf;

use clap::Args;
use isovol::Result;
use isovol::mesh::io::{ReadOptions, read_asset};
use isovol::mesh::{overlapping_shells, shells, validate};

#[derive(Args)]
pub struct InfoArgs {
    /// Mesh file (.glb .gltf .obj .stl .ply .off).
    pub mesh: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Weld tolerance for topology, relative to the bounding-box diagonal (0: bitwise-equal
    /// positions only), as `deform --weld`.
    #[arg(long, default_value_t = 0.0)]
    pub weld: f64,
}

/// Shells listed one by one in the text output (all of them in JSON).
const SHELLS_LISTED: usize = 8;
/// Overlapping shell pairs reported.
const OVERLAPS_LISTED: usize = 16;

pub fn run(args: InfoArgs) -> Result<()> {
    let asset = read_asset(&args.mesh, &ReadOptions { weld: args.weld })?;
    let mesh = asset.surface();
    let stored = asset.stored().vertex_count();
    let v = validate(mesh);
    let bounds = mesh.bounds();
    let shells = shells(mesh);
    let overlaps = overlapping_shells(&shells, OVERLAPS_LISTED);
    let notes = notes(&v, &shells, overlaps.as_deref());
    if args.json {
        let mut value = serde_json::to_value(&v).unwrap_or_default();
        value["file"] = args.mesh.display().to_string().into();
        value["stored_vertices"] = stored.into();
        if let Some((lo, hi)) = bounds {
            value["bounds"] = serde_json::json!({"min": lo.to_array(), "max": hi.to_array()});
        }
        value["shell_volumes"] = shells.iter().map(|s| s.volume).collect::<Vec<_>>().into();
        value["overlapping_shells"] = match &overlaps {
            Some(pairs) => pairs
                .iter()
                .map(|&(a, b)| vec![a, b])
                .collect::<Vec<_>>()
                .into(),
            None => serde_json::Value::Null,
        };
        value["notes"] = notes.clone().into();
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
        return Ok(());
    }
    println!("{}", args.mesh.display());
    if stored == v.vertices {
        println!("  vertices              {}", v.vertices);
    } else {
        println!(
            "  vertices              {} welded ({stored} as stored: split by UVs, normals or \
             materials)",
            v.vertices
        );
    }
    println!("  faces                 {}", v.faces);
    println!("  edges                 {}", v.edges);
    println!("  boundary edges        {}", v.boundary_edges);
    println!("  non-manifold edges    {}", v.non_manifold_edges);
    println!("  inconsistent edges    {}", v.inconsistent_edges);
    println!("  degenerate faces      {}", v.degenerate_faces);
    println!("  non-finite vertices   {}", v.non_finite_vertices);
    println!("  unreferenced vertices {}", v.unreferenced_vertices);
    println!("  shells                {}", v.shells);
    if shells.len() > 1 {
        let open = if v.closed { "" } else { " (the mesh is open)" };
        for (i, s) in shells.iter().enumerate().take(SHELLS_LISTED) {
            println!(
                "    shell {i:<4}          {} faces, signed volume {:.12e}{open}",
                s.faces, s.volume
            );
        }
        if shells.len() > SHELLS_LISTED {
            println!(
                "    ...                 {} more",
                shells.len() - SHELLS_LISTED
            );
        }
    }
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
    for note in &notes {
        println!("  note                  {note}");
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

/// What a user should know before deforming: inside-out meshes and shells, shells that may
/// nest or intersect.
fn notes(
    v: &isovol::mesh::Validation,
    shells: &[isovol::mesh::Shell],
    overlaps: Option<&[(usize, usize)]>,
) -> Vec<String> {
    let mut notes = Vec::new();
    if v.closed && v.signed_volume.is_some_and(|vol| vol < 0.0) {
        notes.push(
            "negative volume: the faces point inward (volume preservation keeps this signed \
             volume)"
                .to_owned(),
        );
    }
    // Shell volumes mean something only for closed shells.
    if shells.len() > 1 && v.closed {
        let inward = shells.iter().filter(|s| s.volume < 0.0).count();
        if inward > 0 {
            notes.push(format!(
                "{inward} shell(s) have negative volume (inward faces: a cavity, or flipped)"
            ));
        }
        notes.push(
            "volume preservation keeps the total signed volume of all shells by default; \
             `deform --volume each` keeps each object's own"
                .to_owned(),
        );
    }
    match overlaps {
        Some([]) => {}
        Some(pairs) => {
            let listed: Vec<String> = pairs.iter().map(|(a, b)| format!("{a}&{b}")).collect();
            notes.push(format!(
                "shells {} have overlapping bounds: they may nest or intersect (intersections \
                 are not detected; intersecting volume counts twice)",
                listed.join(", ")
            ));
        }
        None => notes.push(format!(
            "{} shells: too many to screen for overlaps",
            shells.len()
        )),
    }
    notes
}
