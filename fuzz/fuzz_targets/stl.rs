//! Any bytes: the STL reader returns a model or an error, never panics, and what it returns
//! holds the mesh invariants and survives a binary round trip.

#![no_main]

use libfuzzer_sys::fuzz_target;
use tabby::io::stl;

fuzz_target!(|data: &[u8]| {
    let Ok(model) = stl::read(data) else {
        return;
    };
    assert!(!model.objects.is_empty());
    for object in &model.objects {
        let mesh = &object.mesh;
        mesh.sanity_check();
        assert!(!mesh.triangles.is_empty());
        assert_eq!(mesh.positions.len(), 3 * mesh.triangles.len());
        // Coordinates beyond the f32 range cannot survive the binary format; all others must.
        let fits = mesh
            .positions
            .iter()
            .all(|p| p.abs().max_element() <= f64::from(f32::MAX));
        if fits {
            let back = stl::read(&stl::write_binary(mesh, "fuzz")).expect("own output reads");
            assert_eq!(back.objects[0].mesh.triangles, mesh.triangles);
        }
    }
});
