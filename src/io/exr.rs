//! OpenEXR masks: float32 channels, lossless ZIP compression, so round trips are exact.
//!
//! Channel names: d = 1 `Y`; d = 2 `R`, `G`; d = 3 `R`, `G`, `B`; d = 4 `R`, `G`, `B`, `A`.
//! On import the first valid layer is read and its channels are put in the order Y, R, G, B, A,
//! then any other names alphabetically; float16 channels are widened, integer channels refused.

use std::io::Cursor;

use exr::prelude::{
    read, AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes,
    ReadChannels, ReadLayers, SmallVec, WritableImage,
};

use super::values::to_mask;
use crate::mask::{Mask, MAX_DIM, MAX_SIDE};

/// Channel names by dimension count.
fn channel_names(d: usize) -> &'static [&'static str] {
    match d {
        1 => &["Y"],
        2 => &["R", "G"],
        3 => &["R", "G", "B"],
        _ => &["R", "G", "B", "A"],
    }
}

/// The EXR bytes of `mask` (d ≤ 4), float32, exact.
pub(crate) fn encode_exr(mask: &Mask) -> Result<Vec<u8>, String> {
    let d = mask.dim();
    if d > 4 {
        return Err(format!(
            "EXR export holds at most 4 channels; this mask has d = {d}"
        ));
    }
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = channel_names(d)
        .iter()
        .enumerate()
        .map(|(k, name)| AnyChannel::new(*name, FlatSamples::F32(mask.channel(k))))
        .collect();
    let layer = Layer::new(
        (mask.width(), mask.height()),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let mut out = Vec::new();
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(Cursor::new(&mut out))
        .map_err(|e| format!("EXR encoding failed: {e}"))?;
    Ok(out)
}

/// Sort key of a channel name on import (a layer prefix such as `mask.` is ignored for the
/// Y, R, G, B, A order).
fn rank(name: &str) -> (usize, String) {
    let known = ["Y", "R", "G", "B", "A"];
    let upper = name.rsplit('.').next().unwrap_or(name).to_ascii_uppercase();
    let position = known
        .iter()
        .position(|k| *k == upper)
        .unwrap_or(known.len());
    (position, name.to_string())
}

/// Parses EXR bytes into a mask: d = the first valid layer's channel count (at most 8).
pub(crate) fn decode_exr(bytes: &[u8]) -> Result<Mask, String> {
    // Check the header first, so that a corrupt size never reaches an allocation.
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)
        .map_err(|e| format!("not a readable EXR: {e}"))?;
    for header in meta.headers.iter() {
        let (w, h) = (header.layer_size.width(), header.layer_size.height());
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
            return Err(format!(
                "EXR layer of {w}x{h} pixels: each side must be 1 to {MAX_SIDE}"
            ));
        }
        if header.deep {
            return Err("deep EXR data is not supported".into());
        }
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| format!("corrupt or truncated EXR: {e}"))?;
    let layer = image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut channels: Vec<&AnyChannel<FlatSamples>> = layer.channel_data.list.iter().collect();
    let d = channels.len();
    if d == 0 || d > MAX_DIM {
        return Err(format!(
            "EXR layer has {d} channels; a mask has 1 to {MAX_DIM}"
        ));
    }
    channels.sort_by_key(|c| rank(&c.name.to_string()));
    let mut values = vec![0.0f64; w * h * d];
    for (k, channel) in channels.iter().enumerate() {
        let samples: Vec<f64> = match &channel.sample_data {
            FlatSamples::F32(v) => v.iter().map(|&x| x as f64).collect(),
            FlatSamples::F16(v) => v.iter().map(|x| x.to_f64()).collect(),
            FlatSamples::U32(_) => {
                return Err(format!(
                    "EXR channel {} holds integers, not floats",
                    channel.name
                ))
            }
        };
        if samples.len() != w * h {
            return Err(format!(
                "EXR channel {} has {} samples for {w}x{h} pixels (subsampled channels are not supported)",
                channel.name,
                samples.len()
            ));
        }
        for (i, s) in samples.into_iter().enumerate() {
            values[i * d + k] = s;
        }
    }
    to_mask(w, h, d, &values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_round_trips_exactly_for_every_channel_count() {
        for d in 1..=4 {
            let mask = Mask::white(9, 4, d, 10 + d as u64).unwrap();
            let back = decode_exr(&encode_exr(&mask).unwrap()).unwrap();
            assert_eq!(back, mask, "d = {d}");
        }
        let wide = Mask::white(2, 2, 5, 1).unwrap();
        assert!(encode_exr(&wide).unwrap_err().contains("d = 5"));
    }

    #[test]
    fn channel_order_on_import_follows_y_r_g_b_a_then_names() {
        let mut names = vec!["Z", "A", "G", "B", "R", "Y", "X"];
        names.sort_by_key(|n| rank(n));
        assert_eq!(names, ["Y", "R", "G", "B", "A", "X", "Z"]);
        let mut names = vec!["m.B", "m.r", "m.G"];
        names.sort_by_key(|n| rank(n));
        assert_eq!(names, ["m.r", "m.G", "m.B"]);
    }
}
