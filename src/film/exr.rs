//! OpenEXR output (the renderer's primary, lossless result) and a small reader for tests and
//! reference images.
//!
//! File layout written by [`write_exr`]:
//! - one part, scan lines, ZIP (16 lines) compression, 32-bit float samples, increasing Y;
//! - the unnamed layer's channels keep their names (normally `R`, `G`, `B`, linear sRGB /
//!   Rec. 709 primaries, D65 white, which the `chromaticities` attribute records);
//! - every named layer `L` stores its channel `C` as `L.C` (the usual OpenEXR layer convention,
//!   read by Blender, Nuke, tev, OpenImageIO...);
//! - metadata pairs become `string` attributes. Values are stored as their UTF-8 bytes
//!   (OpenEXR's own library treats them as byte strings). The keys `software`, `owner`,
//!   `comments` and `capDate` fill the standard attributes of that name; other names reserved by
//!   the OpenEXR standard (`channels`, `compression`, ...) are rejected.

use std::collections::HashMap;
use std::path::Path;

use ::exr::meta::attribute::{AttributeValue, Chromaticities, Text};
use ::exr::prelude::{
    read, AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, Image, Layer, LayerAttributes,
    LineOrder, ReadChannels, ReadLayers, SmallVec, Vec2, WritableImage,
};

use super::atomic::write_atomically;

/// A group of equally sized channels. `name: None` is the main (beauty) layer and normally holds
/// `R`, `G`, `B`; a named layer's channels are written as `name.channel`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrLayer {
    pub name: Option<String>,
    /// `(channel name, samples)`; samples are row-major, top row first, `width * height` long.
    pub channels: Vec<(String, Vec<f32>)>,
}

impl ExrLayer {
    /// The unnamed layer with channels `R`, `G`, `B` taken from interleaved pixels.
    pub fn rgb(pixels: &[[f32; 3]]) -> ExrLayer {
        ExrLayer::triples(None, ["R", "G", "B"], pixels)
    }

    /// The layer `name` with three channels `names` taken from interleaved pixels.
    pub fn triples(name: Option<&str>, names: [&str; 3], pixels: &[[f32; 3]]) -> ExrLayer {
        ExrLayer {
            name: name.map(str::to_string),
            channels: (0..3)
                .map(|k| (names[k].to_string(), pixels.iter().map(|p| p[k]).collect()))
                .collect(),
        }
    }
}

/// Standard attribute names that a metadata key may set (they are all `string` attributes).
const TEXT_STANDARD_KEYS: [&str; 4] = ["software", "owner", "comments", "capDate"];

fn text(s: &str, what: &str) -> Result<Text, String> {
    if s.as_bytes().contains(&0) {
        return Err(format!("{what} `{s}` contains a NUL byte"));
    }
    Ok(Text::from_slice_unchecked(s.as_bytes()))
}

fn text_to_string(t: &Text) -> String {
    String::from_utf8_lossy(t.bytes()).into_owned()
}

/// Write a single-part, scan-line, ZIP-compressed float EXR at `path`, atomically (temporary
/// file in the same folder, then rename). See the module docs for the layout. Errors (bad sizes,
/// duplicate or invalid names, I/O) are returned with the path in the message.
pub fn write_exr(
    path: &Path,
    width: usize,
    height: usize,
    layers: &[ExrLayer],
    metadata: &[(String, String)],
) -> Result<(), String> {
    let fail = |msg: String| format!("{}: {msg}", path.display());
    if width == 0 || height == 0 {
        return Err(fail(format!("cannot write an empty {width}x{height} EXR image")));
    }
    if width > i32::MAX as usize || height > i32::MAX as usize {
        return Err(fail(format!("image size {width}x{height} is too large for EXR")));
    }
    let pixels = width
        .checked_mul(height)
        .ok_or_else(|| fail(format!("image size {width}x{height} overflows")))?;

    if layers.iter().filter(|l| l.name.is_none()).count() > 1 {
        return Err(fail("more than one unnamed EXR layer".into()));
    }

    let mut channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    let mut seen = std::collections::HashSet::new();
    for layer in layers {
        if let Some(name) = &layer.name {
            if name.is_empty() {
                return Err(fail(
                    "EXR layer with an empty name (use None for the main layer)".into(),
                ));
            }
        }
        for (channel, samples) in &layer.channels {
            if channel.is_empty() {
                return Err(fail("EXR channel with an empty name".into()));
            }
            let full = match &layer.name {
                Some(layer_name) => format!("{layer_name}.{channel}"),
                None => channel.clone(),
            };
            if samples.len() != pixels {
                return Err(fail(format!(
                    "channel `{full}` has {} samples, expected {width}x{height} = {pixels}",
                    samples.len()
                )));
            }
            if !seen.insert(full.clone()) {
                return Err(fail(format!("duplicate EXR channel `{full}`")));
            }
            if full.len() > 255 {
                return Err(fail(format!("EXR channel name `{full}` is longer than 255 bytes")));
            }
            let name = text(&full, "EXR channel name").map_err(fail)?;
            channels.push(AnyChannel::new(name, FlatSamples::F32(samples.clone())));
        }
    }
    if channels.is_empty() {
        return Err(fail("EXR image without channels".into()));
    }

    let mut attributes = LayerAttributes::default();
    let mut other_keys = std::collections::HashSet::new();
    for (key, value) in metadata {
        if key.is_empty() || key.len() > 255 {
            return Err(fail(format!("invalid EXR attribute name `{key}` (1..=255 bytes)")));
        }
        if !other_keys.insert(key.as_str()) {
            return Err(fail(format!("duplicate metadata key `{key}`")));
        }
        let value = text(value, "metadata value").map_err(fail)?;
        match key.as_str() {
            "software" => attributes.software_name = Some(value),
            "owner" => attributes.owner = Some(value),
            "comments" => attributes.comments = Some(value),
            "capDate" => attributes.capture_date = Some(value),
            _ => {
                if ::exr::meta::header::standard_names::ALL.contains(&key.as_bytes()) {
                    return Err(fail(format!("metadata key `{key}` is a reserved EXR attribute name")));
                }
                let name = text(key, "metadata key").map_err(fail)?;
                attributes.other.insert(name, AttributeValue::Text(value));
            }
        }
    }

    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new((width, height), attributes, encoding, AnyChannels::sort(channels));
    let mut image = Image::from_layer(layer);
    // Linear sRGB: Rec. 709 primaries, D65 white point.
    image.attributes.chromaticities = Some(Chromaticities {
        red: Vec2(0.64, 0.33),
        green: Vec2(0.30, 0.60),
        blue: Vec2(0.15, 0.06),
        white: Vec2(0.3127, 0.3290),
    });

    write_atomically(path, |w| {
        image
            .write()
            .to_buffered(w)
            .map_err(|e| format!("EXR encoding failed: {e}"))
    })
}

type FlatImage = Image<Layer<AnyChannels<FlatSamples>>>;

/// The most samples (pixels × channels, over every header) an EXR may hold for glint to read
/// it: 2³⁰, 4 GiB as f32. A header claiming more is refused before the pixels are allocated.
const MAX_EXR_SAMPLES: u128 = 1 << 30;

fn read_flat(path: &Path) -> Result<FlatImage, String> {
    let meta = ::exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| format!("{}: cannot read EXR: {e}", path.display()))?;
    let samples: u128 = meta
        .headers
        .iter()
        .map(|h| h.layer_size.0 as u128 * h.layer_size.1 as u128 * h.channels.list.len().max(1) as u128)
        .sum();
    if samples > MAX_EXR_SAMPLES {
        let h = &meta.headers[0];
        return Err(format!(
            "{}: EXR of {}x{} pixels and {} channels holds {samples} samples, more than the {MAX_EXR_SAMPLES} \
             glint reads",
            path.display(),
            h.layer_size.0,
            h.layer_size.1,
            h.channels.list.len()
        ));
    }
    read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| format!("{}: cannot read EXR: {e}", path.display()))
}

/// Read the `R`, `G`, `B` channels of the first layer (any sample type, converted to f32).
/// Returns `(width, height, pixels)`, pixels row-major, top row first.
pub fn read_exr_rgb(path: &Path) -> Result<(usize, usize, Vec<[f32; 3]>), String> {
    let image = read_flat(path)?;
    let layer = &image.layer_data;
    let (width, height) = (layer.size.0, layer.size.1);
    let find = |name: &str| -> Result<Vec<f32>, String> {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.bytes() == name.as_bytes())
            .map(|c| c.sample_data.values_as_f32().collect())
            .ok_or_else(|| format!("{}: EXR has no `{name}` channel", path.display()))
    };
    let (r, g, b) = (find("R")?, find("G")?, find("B")?);
    if r.len() != width * height {
        return Err(format!(
            "{}: EXR channel size does not match {width}x{height}",
            path.display()
        ));
    }
    let pixels = (0..width * height).map(|i| [r[i], g[i], b[i]]).collect();
    Ok((width, height, pixels))
}

/// Read every named channel of the first layer: `(width, height, channels)`, channel names as
/// stored (`R`, `albedo.R`, ...), sorted by name.
pub fn read_exr_channels(path: &Path) -> Result<(usize, usize, Vec<(String, Vec<f32>)>), String> {
    let image = read_flat(path)?;
    let layer = &image.layer_data;
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| (text_to_string(&c.name), c.sample_data.values_as_f32().collect()))
        .collect();
    Ok((layer.size.0, layer.size.1, channels))
}

/// Read the string attributes of the first layer, as written by [`write_exr`]'s `metadata`
/// (custom text attributes plus `software`, `owner`, `comments`, `capDate` if present), sorted
/// by key. Only the header is read.
pub fn read_exr_metadata(path: &Path) -> Result<Vec<(String, String)>, String> {
    let meta = ::exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| format!("{}: cannot read EXR header: {e}", path.display()))?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| format!("{}: EXR has no header", path.display()))?;
    let attrs = &header.own_attributes;
    let mut out: HashMap<String, String> = HashMap::new();
    let standard = [&attrs.software_name, &attrs.owner, &attrs.comments, &attrs.capture_date];
    for (key, value) in TEXT_STANDARD_KEYS.iter().zip(standard) {
        if let Some(v) = value {
            out.insert(key.to_string(), text_to_string(v));
        }
    }
    for (key, value) in attrs.other.iter().chain(header.shared_attributes.other.iter()) {
        if let AttributeValue::Text(v) = value {
            out.insert(text_to_string(key), text_to_string(v));
        }
    }
    let mut out: Vec<(String, String)> = out.into_iter().collect();
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder and the path `name` in it. One folder per test: tests run in parallel and
    /// one checks for leftover temp files.
    fn scratch(name: &str) -> (crate::test_dir::TempDir, std::path::PathBuf) {
        let dir = crate::test_dir::TempDir::new(&format!("film-{name}"));
        let path = dir.join(name);
        (dir, path)
    }

    fn pattern(n: usize, seed: u32) -> Vec<f32> {
        // Awkward values: negative, tiny, huge, non-representable in f16, plus inf and NaN.
        (0..n)
            .map(|i| match i % 11 {
                0 => f32::INFINITY,
                1 => -1.5e-39, // subnormal
                2 => f32::NAN,
                _ => ((i as u32).wrapping_mul(2654435761).wrapping_add(seed) as f32).sin() * 1e4 / (1 + i) as f32,
            })
            .collect()
    }

    /// A header whose data window claims ~2³⁷ pixels (a fuzzed environment map asked for a
    /// 515 GB allocation and aborted) is refused before any pixel is allocated.
    #[test]
    fn huge_data_window_is_an_error_not_an_allocation() {
        let (_dir, path) = scratch("huge.exr");
        write_exr(&path, 4, 4, &[ExrLayer::rgb(&[[0.5; 3]; 16])], &[]).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        let key = b"dataWindow\0box2i\0";
        let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
        // box2i: xMin, yMin, xMax, yMax.
        bytes[at + 8..at + 12].copy_from_slice(&(1i32 << 20).to_le_bytes());
        bytes[at + 12..at + 16].copy_from_slice(&(1i32 << 17).to_le_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let e = read_exr_rgb(&path).unwrap_err();
        eprintln!("{e}");
        assert!(e.contains("more than the 1073741824 glint reads"), "{e}");
    }

    #[test]
    fn exr_round_trip_bits_layers_and_metadata() {
        let (w, h) = (37, 19);
        let n = w * h;
        let (p1, p2, p3) = (pattern(n, 1), pattern(n, 2), pattern(n, 3));
        let rgb: Vec<[f32; 3]> = (0..n).map(|i| [p1[i], p2[i], p3[i]]).collect();
        let albedo = ExrLayer {
            name: Some("albedo".into()),
            channels: vec![
                ("R".into(), pattern(n, 7)),
                ("G".into(), pattern(n, 8)),
                ("B".into(), pattern(n, 9)),
            ],
        };
        let var = ExrLayer {
            name: Some("variance".into()),
            channels: vec![("Y".into(), pattern(n, 11))],
        };
        let meta = vec![
            ("spp".to_string(), "64".to_string()),
            ("seed".to_string(), "12345".to_string()),
            ("scene".to_string(), "scenes/cornell.toml — ünïcode".to_string()),
            ("software".to_string(), "glint 0.1.0".to_string()),
            ("device".to_string(), "llvmpipe (LLVM 15.0.6, 256 bits)".to_string()),
        ];
        let (_dir, path) = scratch("round_trip.exr");
        write_exr(&path, w, h, &[ExrLayer::rgb(&rgb), albedo.clone(), var.clone()], &meta).unwrap();

        // No temporary file left behind.
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty());

        let (rw, rh, back) = read_exr_rgb(&path).unwrap();
        assert_eq!((rw, rh), (w, h));
        for (a, b) in rgb.iter().zip(&back) {
            for c in 0..3 {
                assert_eq!(a[c].to_bits(), b[c].to_bits());
            }
        }

        let (_, _, channels) = read_exr_channels(&path).unwrap();
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "variance.Y"]);
        let get = |name: &str| &channels.iter().find(|(n, _)| n == name).unwrap().1;
        for (c, samples) in &albedo.channels {
            let back = get(&format!("albedo.{c}"));
            assert!(samples.iter().zip(back).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
        assert!(var.channels[0]
            .1
            .iter()
            .zip(get("variance.Y"))
            .all(|(a, b)| a.to_bits() == b.to_bits()));

        // Metadata, read back through the exr crate's header reader.
        let back_meta = read_exr_metadata(&path).unwrap();
        for (k, v) in &meta {
            assert!(
                back_meta.contains(&(k.clone(), v.clone())),
                "missing {k}={v} in {back_meta:?}"
            );
        }
        // And the raw attribute really is a text attribute named `spp`.
        let header = ::exr::meta::MetaData::read_from_file(&path, false)
            .unwrap()
            .headers
            .remove(0);
        let spp = header.own_attributes.other.get(&Text::from("spp")).unwrap();
        assert!(matches!(spp, AttributeValue::Text(t) if t.bytes() == b"64"));
        assert!(header.shared_attributes.chromaticities.is_some());
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn exr_errors_name_the_path() {
        let (_dir, path) = scratch("bad.exr");
        let rgb = vec![[0.0f32; 3]; 4];
        // wrong size
        let e = write_exr(&path, 3, 3, &[ExrLayer::rgb(&rgb)], &[]).unwrap_err();
        assert!(e.contains("bad.exr"), "{e}");
        // reserved attribute
        let e = write_exr(&path, 2, 2, &[ExrLayer::rgb(&rgb)], &[("channels".into(), "x".into())]).unwrap_err();
        assert!(e.contains("reserved"), "{e}");
        // duplicate channel
        let dup = ExrLayer {
            name: None,
            channels: vec![("R".into(), vec![0.0; 4])],
        };
        assert!(write_exr(&path, 2, 2, &[ExrLayer::rgb(&rgb), dup], &[]).is_err());
        // unwritable folder
        let nowhere = Path::new("/nonexistent-glint-dir/x.exr");
        let e = write_exr(nowhere, 2, 2, &[ExrLayer::rgb(&rgb)], &[]).unwrap_err();
        assert!(e.contains("/nonexistent-glint-dir/x.exr"), "{e}");
        // missing file
        let e = read_exr_rgb(Path::new("/nonexistent-glint-dir/y.exr")).unwrap_err();
        assert!(e.contains("y.exr"), "{e}");
        assert!(!path.exists());
    }

    #[test]
    fn exr_overwrite_replaces_atomically() {
        let (_dir, path) = scratch("overwrite.exr");
        write_exr(&path, 1, 1, &[ExrLayer::rgb(&[[1.0, 2.0, 3.0]])], &[]).unwrap();
        // A failing second write leaves the first image intact.
        assert!(write_exr(&path, 1, 1, &[ExrLayer::rgb(&[[0.0; 3]; 2])], &[]).is_err());
        assert_eq!(read_exr_rgb(&path).unwrap().2, vec![[1.0, 2.0, 3.0]]);
        write_exr(&path, 1, 1, &[ExrLayer::rgb(&[[4.0, 5.0, 6.0]])], &[]).unwrap();
        assert_eq!(read_exr_rgb(&path).unwrap().2, vec![[4.0, 5.0, 6.0]]);
        std::fs::remove_file(&path).unwrap();
    }
}
