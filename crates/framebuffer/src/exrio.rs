//! OpenEXR planes for other renderers' outputs and inputs: reading every channel by
//! name, writing named `f32` planes.

use std::path::Path;

use crate::{FramebufferError, write_atomically};

/// Channels of an OpenEXR layer by name, each a row-major `f32` plane.
pub type ExrChannels = std::collections::BTreeMap<String, Vec<f32>>;

/// Every channel of the first layer of an OpenEXR file as f32 planes (row-major), with
/// the image size: for reading other renderers' AOVs.
pub fn read_exr_channels(path: &Path) -> Result<(u32, u32, ExrChannels), FramebufferError> {
    use exr::prelude::*;
    let bad = |reason: String| FramebufferError::Exr {
        path: path.to_path_buf(),
        reason,
    };
    let image = read_all_flat_layers_from_file(path).map_err(|e| bad(e.to_string()))?;
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| bad("no layer".into()))?;
    let size = layer.size;
    let mut out = std::collections::BTreeMap::new();
    for ch in &layer.channel_data.list {
        let v: Vec<f32> = match &ch.sample_data {
            FlatSamples::F16(s) => s.iter().map(|x| x.to_f32()).collect(),
            FlatSamples::F32(s) => s.clone(),
            FlatSamples::U32(s) => s.iter().map(|&x| x as f32).collect(),
        };
        out.insert(ch.name.to_string(), v);
    }
    Ok((size.0 as u32, size.1 as u32, out))
}

/// Writes `f32` planes (row-major, `width x height` each, with their channel names) as
/// one OpenEXR image, atomically: for data other renderers or scripts read.
pub fn write_exr_channels(
    path: &Path,
    width: u32,
    height: u32,
    planes: &[(&str, &[f32])],
) -> Result<(), FramebufferError> {
    use exr::prelude::*;
    let bad = |reason: String| FramebufferError::Exr {
        path: path.to_path_buf(),
        reason,
    };
    let n = (width as usize) * (height as usize);
    if let Some((name, p)) = planes.iter().find(|(_, p)| p.len() != n) {
        return Err(bad(format!(
            "channel {name}: {} values for a {width}x{height} image",
            p.len()
        )));
    }
    let channels = planes
        .iter()
        .map(|(name, p)| AnyChannel::new(*name, FlatSamples::F32(p.to_vec())))
        .collect();
    write_layer(path, width, height, channels)
}

/// Writes `channels` as one losslessly compressed OpenEXR layer, atomically.
pub(crate) fn write_layer(
    path: &Path,
    width: u32,
    height: u32,
    channels: Vec<exr::prelude::AnyChannel<exr::prelude::FlatSamples>>,
) -> Result<(), FramebufferError> {
    use exr::prelude::*;
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::named("texfrac"),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let image = Image::from_layer(layer);
    write_atomically(path, |file| {
        image
            .write()
            .to_buffered(std::io::BufWriter::new(file))
            .map_err(|e| FramebufferError::Exr {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })
    })
}
