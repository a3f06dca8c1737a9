//! The other untrusted inputs: OBJ and PLY meshes, Bezier patch files, and images (PNG or
//! JPEG) as textures and as height tables. The first byte picks the loader.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    match which % 5 {
        0 => {
            let _ = texfrac_meshio::read_mesh(rest, "obj");
        }
        1 => {
            let _ = texfrac_meshio::read_mesh(rest, "ply");
        }
        2 => {
            if let Ok(text) = std::str::from_utf8(rest) {
                let _ = texfrac_meshio::read_patches(text);
            }
        }
        3 => {
            let _ = texfrac_texture::ImageTexture::decode(rest, Path::new("fuzz.png"));
        }
        _ => {
            let _ = texfrac_texture::HeightTable::decode(rest, Path::new("fuzz.png"));
        }
    }
});
