//! Any bytes: the 3MF reader returns a package or an error, never panics, and the model it
//! gives holds the mesh invariants.

#![no_main]

use libfuzzer_sys::fuzz_target;
use tabby::io::threemf;

fuzz_target!(|data: &[u8]| {
    let Ok(package) = threemf::read(data) else {
        return;
    };
    for object in &package.to_model().objects {
        object.mesh.sanity_check();
    }
});
