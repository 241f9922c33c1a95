//! Any bytes: the OBJ reader returns a model or an error, never panics, and every object it
//! returns holds the mesh invariants and uses each of its vertices.

#![no_main]

use libfuzzer_sys::fuzz_target;
use tabby::io::obj;

fuzz_target!(|data: &[u8]| {
    let Ok(model) = obj::read(data) else {
        return;
    };
    assert!(!model.objects.is_empty());
    for object in &model.objects {
        let mesh = &object.mesh;
        mesh.sanity_check();
        assert!(!mesh.triangles.is_empty());
        let mut used = vec![false; mesh.positions.len()];
        for &v in mesh.triangles.iter().flatten() {
            used[v as usize] = true;
        }
        assert!(used.iter().all(|&u| u), "an object holds an unused vertex");
    }
});
