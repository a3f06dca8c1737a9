//! Windows of the image ([`Control::window`]): every figure by both renderers, drawn in
//! windows on odd boundaries, of a single pixel, a row, a column and the whole image,
//! holds every bit (colour and AOVs) the same pixels have in the whole image, with one
//! sample a pixel and with several; windows that are empty or reach outside the image are
//! refused.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_render::{Control, RenderError, Renderer, Window, render};
use texfrac_scene::{FIGURES, Scene};

/// An odd size, so that no window below lines up with a power of two.
const WIDTH: u32 = 53;
const HEIGHT: u32 = 41;

/// A pixel's bits: colour, depth, normal, uv and id.
fn pixel_bits(p: &Pixel) -> [u32; 10] {
    let f = |v: f32| v.to_bits();
    let [r, g, b] = p.color.map(f);
    let [nx, ny, nz] = p.normal.map(f);
    let [u, v] = p.uv.map(f);
    [r, g, b, f(p.depth), nx, ny, nz, u, v, p.id]
}

/// The bits of `window`'s pixels of the whole image `whole`, row by row.
fn cut(whole: &Framebuffer, window: Window) -> Vec<[u32; 10]> {
    let w = whole.width() as usize;
    let rows = window.y as usize..(window.y + window.height) as usize;
    rows.flat_map(|y| {
        let start = y * w + window.x as usize;
        whole.pixels()[start..start + window.width as usize]
            .iter()
            .map(pixel_bits)
    })
    .collect()
}

/// The windows every scene is drawn in: corners, a pixel, a row, a column, odd
/// rectangles across the middle, the whole image, and a few at random (seeded).
fn windows() -> Vec<Window> {
    let at = |x, y, width, height| Window {
        x,
        y,
        width,
        height,
    };
    let mut out = vec![
        at(0, 0, 1, 1),
        at(WIDTH - 1, HEIGHT - 1, 1, 1),
        at(26, 20, 1, 1),
        at(0, 17, WIDTH, 1),
        at(31, 0, 1, HEIGHT),
        at(7, 5, 13, 11),
        at(19, 23, 34, 18),
        Window::whole(WIDTH, HEIGHT),
    ];
    let mut rng = Pcg32::seed_from_u64(42);
    for _ in 0..3 {
        let (x, y) = (rng.random_range(0..WIDTH), rng.random_range(0..HEIGHT));
        let width = rng.random_range(1..=WIDTH - x);
        let height = rng.random_range(1..=HEIGHT - y);
        out.push(at(x, y, width, height));
    }
    out
}

/// `scene`'s whole image, or `None` where `renderer` cannot draw it (the priority
/// renderer and unbounded objects or tile sets).
fn whole(scene: &Scene) -> Option<Framebuffer> {
    match render(scene, &Control::new()) {
        Ok((fb, _)) => Some(fb),
        Err(RenderError::Unsupported { .. }) => None,
        Err(e) => panic!("{e}"),
    }
}

/// Holds every window of `scene` to the whole image's pixels; whether it could be drawn.
fn windows_match(scene: &Scene, what: &str) -> bool {
    let Some(full) = whole(scene) else {
        return false;
    };
    for window in windows() {
        let (fb, stats) = render(scene, &Control::new().window(window)).unwrap();
        assert_eq!((fb.width(), fb.height()), (window.width, window.height));
        assert_eq!(stats.non_finite, 0, "{what}, {window}");
        let got: Vec<[u32; 10]> = fb.pixels().iter().map(pixel_bits).collect();
        let want = cut(&full, window);
        if let Some(k) = (0..got.len()).find(|&k| got[k] != want[k]) {
            let (x, y) = (
                window.x + k as u32 % window.width,
                window.y + k as u32 / window.width,
            );
            panic!("{what}, window {window}: pixel ({x}, {y}) differs from the whole image's");
        }
    }
    true
}

#[test]
fn windows_hold_the_whole_images_bits_for_every_figure_and_both_renderers() {
    let mut drawn = [0; 2];
    for f in FIGURES {
        for (k, renderer) in [Renderer::Raytrace, Renderer::Priority]
            .into_iter()
            .enumerate()
        {
            // Several samples a pixel jitter by the pixel's index in the whole image;
            // the priority renderer takes one sample a pixel whatever spp says.
            let spps: &[u32] = if renderer == Renderer::Raytrace {
                &[1, 3]
            } else {
                &[1]
            };
            for &spp in spps {
                let mut scene = f.scene().unwrap();
                scene.settings.renderer = renderer;
                scene
                    .override_settings(Some(WIDTH), Some(HEIGHT), Some(spp))
                    .unwrap();
                let what = format!("{} by {renderer:?}, spp {spp}", f.name);
                drawn[k] += usize::from(windows_match(&scene, &what));
            }
        }
    }
    // Every figure ray-traced twice; the priority renderer draws the bounded ones.
    assert_eq!(drawn[0], 2 * FIGURES.len());
    assert!(drawn[1] >= 4, "{} figures by visible priority", drawn[1]);
}

#[test]
fn a_window_counts_its_own_rays() {
    let mut scene = texfrac_scene::figure("quadrics").unwrap().scene().unwrap();
    scene
        .override_settings(Some(WIDTH), Some(HEIGHT), Some(4))
        .unwrap();
    scene.settings.renderer = Renderer::Raytrace;
    let window = Window {
        x: 3,
        y: 4,
        width: 5,
        height: 6,
    };
    let (_, stats) = render(&scene, &Control::new().window(window)).unwrap();
    // The centre ray and four jittered ones for each of the 30 pixels.
    assert_eq!(stats.primary_rays, 30 * 5);
}

#[test]
fn empty_windows_and_windows_past_the_image_are_refused() {
    let mut scene = texfrac_scene::figure("quadrics").unwrap().scene().unwrap();
    scene
        .override_settings(Some(WIDTH), Some(HEIGHT), Some(1))
        .unwrap();
    let at = |x, y, width, height| Window {
        x,
        y,
        width,
        height,
    };
    let cases = [
        (at(0, 0, 0, 5), "must hold at least one pixel"),
        (at(3, 3, 5, 0), "must hold at least one pixel"),
        (
            at(50, 0, 4, 1),
            "columns 50 to 53 reach past the image's width 53",
        ),
        (
            at(0, 41, 1, 1),
            "rows 41 to 41 reach past the image's height 41",
        ),
        // Far past u32's end: the sum must not wrap round into the image.
        (at(u32::MAX, 0, 2, 1), "reach past the image's width 53"),
    ];
    for renderer in [Renderer::Raytrace, Renderer::Priority] {
        for (window, reason) in cases {
            let control = Control::new().window(window).renderer(renderer);
            match render(&scene, &control) {
                Err(e @ RenderError::Window { window: w, .. }) => {
                    assert_eq!(w, window);
                    let message = e.to_string();
                    assert!(
                        message.starts_with(&format!("window {window}: ")),
                        "{message}"
                    );
                    assert!(message.contains(reason), "{message}");
                }
                other => panic!("{window} by {renderer:?}: {:?}", other.map(|_| ())),
            }
        }
    }
}
