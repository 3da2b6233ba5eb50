//! A live preview in the tev image viewer (<https://github.com/Tom94/tev>) over its TCP
//! protocol, as `glint render --display HOST:PORT` streams it.
//!
//! Every packet is a little-endian u32 length (of the whole packet, these four bytes included),
//! a u8 type and its fields; strings are UTF-8 and zero-terminated. Sent here:
//! - type 4, create image: grab focus (u8), name, width (i32), height (i32), channel count
//!   (i32), channel names;
//! - type 6, update image (v3): grab focus (u8), name, channel count (i32), channel names,
//!   x, y, width, height (i32), per channel an offset and a stride (i64, in floats), then the
//!   tile's floats, pixel-interleaved (channel c of pixel i at offset_c + i · stride_c).
//!
//! Images go in tiles of at most [`TILE`] × [`TILE`] pixels, as tev's own client sends them.

use std::io::Write;
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Packet types of tev's protocol.
pub const PACKET_CREATE_IMAGE: u8 = 4;
pub const PACKET_UPDATE_IMAGE_V3: u8 = 6;
/// Side of the largest tile one update packet carries.
pub const TILE: u32 = 128;
/// The channels glint sends: linear sRGB.
pub const CHANNELS: [&str; 3] = ["R", "G", "B"];
/// How long connecting and each write may take before the display is given up.
const TIMEOUT: Duration = Duration::from_secs(5);

/// An image open in a tev instance.
pub struct TevDisplay {
    stream: TcpStream,
    name: String,
    width: u32,
    height: u32,
}

fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend(s.bytes().filter(|&c| c != 0));
    b.push(0);
}

fn packet(kind: u8, body: &[u8]) -> Vec<u8> {
    let mut p = Vec::with_capacity(body.len() + 5);
    p.extend(((body.len() + 5) as u32).to_le_bytes());
    p.push(kind);
    p.extend(body);
    p
}

impl TevDisplay {
    /// Connects to tev at `addr` (`HOST:PORT`) and creates the image `name` of `width` ×
    /// `height` R, G, B pixels (an image of that name is replaced).
    pub fn connect(addr: &str, name: &str, width: u32, height: u32) -> Result<Self, String> {
        let fail = |e: &dyn std::fmt::Display| format!("--display {addr}: cannot reach tev: {e}");
        let sock = addr
            .to_socket_addrs()
            .map_err(|e| fail(&e))?
            .next()
            .ok_or_else(|| fail(&"no address"))?;
        let stream = TcpStream::connect_timeout(&sock, TIMEOUT).map_err(|e| fail(&e))?;
        stream.set_write_timeout(Some(TIMEOUT)).map_err(|e| fail(&e))?;
        stream.set_nodelay(true).map_err(|e| fail(&e))?;
        let mut d = TevDisplay {
            stream,
            name: name.to_string(),
            width,
            height,
        };
        let mut body = vec![1u8];
        put_str(&mut body, name);
        body.extend((width as i32).to_le_bytes());
        body.extend((height as i32).to_le_bytes());
        body.extend((CHANNELS.len() as i32).to_le_bytes());
        for c in CHANNELS {
            put_str(&mut body, c);
        }
        d.stream
            .write_all(&packet(PACKET_CREATE_IMAGE, &body))
            .map_err(|e| fail(&e))?;
        Ok(d)
    }

    /// Sends the whole image (`width × height` linear-sRGB pixels, row-major, top row first).
    pub fn update(&mut self, rgb: &[[f32; 3]]) -> std::io::Result<()> {
        if rgb.len() != self.width as usize * self.height as usize {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{} pixels for a {}x{} image", rgb.len(), self.width, self.height),
            ));
        }
        for y0 in (0..self.height).step_by(TILE as usize) {
            for x0 in (0..self.width).step_by(TILE as usize) {
                let (w, h) = (TILE.min(self.width - x0), TILE.min(self.height - y0));
                let mut body = vec![0u8];
                put_str(&mut body, &self.name);
                body.extend((CHANNELS.len() as i32).to_le_bytes());
                for c in CHANNELS {
                    put_str(&mut body, c);
                }
                for v in [x0, y0, w, h] {
                    body.extend((v as i32).to_le_bytes());
                }
                for c in 0..CHANNELS.len() as i64 {
                    body.extend(c.to_le_bytes());
                }
                for _ in 0..CHANNELS.len() {
                    body.extend((CHANNELS.len() as i64).to_le_bytes());
                }
                for y in y0..y0 + h {
                    let row = (y * self.width + x0) as usize;
                    for p in &rgb[row..row + w as usize] {
                        p.iter().for_each(|v| body.extend(v.to_le_bytes()));
                    }
                }
                self.stream.write_all(&packet(PACKET_UPDATE_IMAGE_V3, &body))?;
            }
        }
        self.stream.flush()
    }
}
