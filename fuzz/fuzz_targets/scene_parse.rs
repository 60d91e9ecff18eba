//! Any text: the scene parser returns a scene or an error naming a line and field, never
//! panics; a scene it accepts can be traced (small ones are) without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use schlick_rtl::scene::{format, geometry, specular};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match format::parse(text) {
        Ok(scene) => {
            // Tracing cost grows with the image: keep each run short.
            if scene.image.width * scene.image.height <= 4096 && scene.objects.len() <= 16 {
                let frame = geometry::trace(&scene);
                assert_eq!(
                    frame.base.len() as u32,
                    scene.image.width * scene.image.height
                );
                assert!(frame.samples.iter().all(|s| s.c > 0.0 && s.c <= 1.0));
                if let Ok(setup) = specular::UnitSetup::new(&scene, 6) {
                    let vectors = specular::collect(&frame, &setup);
                    assert!(vectors.inputs.len() as u64 <= vectors.pairs);
                }
            }
        }
        Err(e) => {
            assert!(!e.field.is_empty());
            assert!(!e.legal.is_empty());
            if let Some(line) = e.line {
                assert!(line >= 1 && line <= text.lines().count().max(1) + 1, "{e}");
            }
        }
    }
});
