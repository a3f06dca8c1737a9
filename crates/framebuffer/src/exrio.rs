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
    write_exr_channels_with(path, width, height, planes, &[])
}

/// A header attribute of [`write_exr_channels_with`]: OpenEXR's `int` or `double`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExrAttribute {
    /// A 32-bit integer.
    Int(i32),
    /// A 64-bit float.
    Double(f64),
}

/// [`write_exr_channels`] with named attributes in the layer's header (as `texfrac:x0`).
pub fn write_exr_channels_with(
    path: &Path,
    width: u32,
    height: u32,
    planes: &[(&str, &[f32])],
    attributes: &[(&str, ExrAttribute)],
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
    let mut header = exr::prelude::LayerAttributes::named("texfrac");
    for (name, value) in attributes {
        let value = match *value {
            ExrAttribute::Int(v) => AttributeValue::I32(v),
            ExrAttribute::Double(v) => AttributeValue::F64(v),
        };
        header.other.insert(Text::from(*name), value);
    }
    write_layer_with(path, width, height, channels, header)
}

/// Writes `channels` as one losslessly compressed OpenEXR layer, atomically.
pub(crate) fn write_layer(
    path: &Path,
    width: u32,
    height: u32,
    channels: Vec<exr::prelude::AnyChannel<exr::prelude::FlatSamples>>,
) -> Result<(), FramebufferError> {
    let header = exr::prelude::LayerAttributes::named("texfrac");
    write_layer_with(path, width, height, channels, header)
}

fn write_layer_with(
    path: &Path,
    width: u32,
    height: u32,
    channels: Vec<exr::prelude::AnyChannel<exr::prelude::FlatSamples>>,
    header: exr::prelude::LayerAttributes,
) -> Result<(), FramebufferError> {
    use exr::prelude::*;
    let layer = Layer::new(
        (width as usize, height as usize),
        header,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let image = Image::from_layer(layer);
    let bad = |e: exr::error::Error| FramebufferError::Exr {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    if image.layer_data.attributes.other.is_empty() {
        return write_atomically(path, |file| {
            image
                .write()
                .to_buffered(std::io::BufWriter::new(file))
                .map_err(bad)
        });
    }
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write().to_buffered(&mut bytes).map_err(bad)?;
    let mut bytes = bytes.into_inner();
    sort_own_attributes(&mut bytes);
    write_atomically(path, |file| {
        use std::io::Write;
        file.write_all(&bytes)
            .map_err(|source| FramebufferError::Io {
                path: path.to_path_buf(),
                source,
            })
    })
}

/// Puts a single-part file's `texfrac:` header attributes last, in name order: the exr
/// crate writes its extra attributes in a hash map's order, which changes from run to run,
/// and files must be the same bytes each run. Readers take attributes in any order.
fn sort_own_attributes(bytes: &mut [u8]) -> Option<()> {
    let mut spans = Vec::new();
    let mut at = 8;
    while *bytes.get(at)? != 0 {
        let name_end = at + bytes.get(at..)?.iter().position(|&b| b == 0)?;
        let type_end = name_end + 1 + bytes.get(name_end + 1..)?.iter().position(|&b| b == 0)?;
        let size = bytes.get(type_end + 1..type_end + 5)?;
        let size = i32::from_le_bytes([size[0], size[1], size[2], size[3]]);
        let end = type_end + 5 + usize::try_from(size).ok()?;
        spans.push((bytes.get(at..name_end)?.to_vec(), at..end));
        at = end;
    }
    let whole = spans.first()?.1.start..at;
    let (mut ours, theirs): (Vec<_>, Vec<_>) = spans
        .into_iter()
        .partition(|(name, _)| name.starts_with(b"texfrac:"));
    ours.sort_by(|a, b| a.0.cmp(&b.0));
    let sorted: Vec<u8> = theirs
        .iter()
        .chain(&ours)
        .flat_map(|(_, r)| bytes[r.clone()].to_vec())
        .collect();
    bytes[whole].copy_from_slice(&sorted);
    Some(())
}
