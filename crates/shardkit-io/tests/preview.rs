//! The preview draws the fragments, outer faces in their material's colour and inside
//! faces in the inside material's, on a background, as a PNG that decodes.

mod common;

use shardkit::{builtin, fracture, Method, PlanarOptions, Solid};
use shardkit_io::{render_preview, write_preview, Material, PreviewOptions, Scene};

#[test]
fn preview_shows_outer_and_inside_colours_and_writes_a_png() {
    let mut scene = Scene::single("sphere", builtin::uv_sphere(1.0, 32, 16));
    scene.materials[0].base_color = [0.1, 0.3, 0.9, 1.0];
    scene.inside = Some(Material {
        base_color: [0.9, 0.2, 0.1, 1.0],
        ..Material::inside()
    });
    let solid = Solid::new(scene.objects[0].mesh.clone()).unwrap();
    let frags = fracture(
        &solid,
        &Method::Planar(PlanarOptions {
            pieces: 12,
            seed: 2,
            ..Default::default()
        }),
    )
    .unwrap();
    let meshes: Vec<_> = frags.iter().map(|f| f.mesh()).collect();
    let options = PreviewOptions {
        width: 320,
        height: 240,
        ..Default::default()
    };
    let pic = render_preview(&meshes, &scene, &options);
    assert_eq!((pic.width, pic.height), (320, 240));
    assert_eq!(pic.rgb.len(), 320 * 240 * 3);
    let px: Vec<[u8; 3]> = pic
        .rgb
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let blue = px.iter().filter(|p| p[2] > p[0].saturating_add(40)).count();
    let red = px.iter().filter(|p| p[0] > p[2].saturating_add(40)).count();
    let background = px[0];
    assert!(background.iter().all(|&c| c > 150), "{background:?}");
    assert!(blue > 2000, "{blue} outer pixels");
    assert!(red > 300, "{red} inside pixels");
    // Lit: the outer faces are not one flat colour.
    let shades: std::collections::BTreeSet<u8> = px
        .iter()
        .filter(|p| p[2] > p[0].saturating_add(40))
        .map(|p| p[2])
        .collect();
    assert!(shades.len() > 20, "{} shades", shades.len());
    // Assembled (no explosion) the inside faces are hidden.
    let closed = render_preview(
        &meshes,
        &scene,
        &PreviewOptions {
            explode: 0.0,
            ..options
        },
    );
    let red_closed = closed
        .rgb
        .chunks_exact(3)
        .filter(|c| c[0] > c[2].saturating_add(40))
        .count();
    assert!(red_closed * 10 < red, "{red_closed} vs {red}");

    let path = common::scratch("preview").join("sphere.png");
    write_preview(&path, &meshes, &scene, &options).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (320, 240));
    assert_eq!(&buf[..info.buffer_size()], pic.rgb.as_slice());
}
