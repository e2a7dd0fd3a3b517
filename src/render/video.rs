//! A run as a moving picture: frames rendered with one camera, written as an animated PNG, a PNG sequence, or an MP4 through `ffmpeg`.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::image::Image;
use super::{Camera, RenderOptions, Renderer, View};
use crate::frame::Frame;

/// Most frames one video may have.
pub const MAX_VIDEO_FRAMES: usize = 3000;

/// How a video is written, chosen by the output path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// One animated PNG (APNG; plays in browsers, shows its first frame elsewhere): `*.png`.
    AnimatedPng,
    /// A folder of `frame_0000.png`, `frame_0001.png`, …: a path without an extension or ending
    /// in `/`.
    PngSequence,
    /// H.264 MP4 through the `ffmpeg` program: `*.mp4`.
    Mp4,
}

impl VideoFormat {
    /// The format an output path asks for, or why it asks for none.
    pub fn of(path: &Path) -> Result<Self, String> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        let dir_like = path.as_os_str().to_string_lossy().ends_with('/') || path.is_dir();
        match ext.as_deref() {
            _ if dir_like => Ok(Self::PngSequence),
            Some("png" | "apng") => Ok(Self::AnimatedPng),
            Some("mp4") => Ok(Self::Mp4),
            None => Ok(Self::PngSequence),
            Some(other) => Err(format!(
                "{}: a video is written as .png (animated PNG), .mp4 (with ffmpeg) or a folder of PNGs, not .{other}",
                path.display()
            )),
        }
    }
}

/// How a video is written and played.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VideoSpec {
    /// File format.
    pub format: VideoFormat,
    /// Playback rate, frames per second.
    pub fps: u16,
}

/// Whether an `ffmpeg` program can be run.
pub fn ffmpeg_available() -> bool {
    std::process::Command::new("ffmpeg")
        .arg("-version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Renders `frames` with one camera that holds every frame's bodies (so the picture does not
/// jump) and writes them to `out` as `video` says. `progress` gets (frames done, frames).
/// Returns the files written.
pub fn write_video(
    renderer: &Renderer,
    frames: &[Frame],
    view: View,
    opts: &RenderOptions,
    video: &VideoSpec,
    out: &Path,
    mut progress: impl FnMut(usize, usize),
) -> anyhow::Result<Vec<PathBuf>> {
    let Some(first) = frames.first() else { anyhow::bail!("no frames to write") };
    if frames.len() > MAX_VIDEO_FRAMES {
        anyhow::bail!("{} frames: at most {MAX_VIDEO_FRAMES}", frames.len());
    }
    let VideoSpec { format, fps } = video;
    anyhow::ensure!(*fps > 0, "fps must be at least 1");
    let mut cam = Camera::fit(view, first);
    for f in frames {
        cam.include(f);
    }
    let mut sink = Sink::open(format, out, frames.len(), *fps, (opts.width, opts.height))?;
    for (k, f) in frames.iter().enumerate() {
        let img = renderer.render(f, &cam, opts)?;
        sink.push(k, &img)?;
        progress(k + 1, frames.len());
    }
    sink.finish()
}

/// Where the frames go as they are rendered.
enum Sink {
    Apng(png::Writer<std::io::BufWriter<std::fs::File>>, PathBuf),
    Sequence(PathBuf, Vec<PathBuf>),
    Ffmpeg(std::process::Child, PathBuf),
}

impl Sink {
    fn open(format: &VideoFormat, out: &Path, count: usize, fps: u16, size: (u32, u32)) -> anyhow::Result<Self> {
        let cannot = |e: std::io::Error| anyhow::anyhow!("{}: cannot write: {e}", out.display());
        Ok(match format {
            VideoFormat::AnimatedPng => {
                let file = std::io::BufWriter::new(std::fs::File::create(out).map_err(cannot)?);
                let mut enc = png::Encoder::new(file, size.0, size.1);
                enc.set_color(png::ColorType::Rgba);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_animated(u32::try_from(count)?, 0)?;
                enc.set_frame_delay(1, fps)?;
                Self::Apng(enc.write_header()?, out.to_owned())
            }
            VideoFormat::PngSequence => {
                std::fs::create_dir_all(out).map_err(cannot)?;
                Self::Sequence(out.to_owned(), Vec::with_capacity(count))
            }
            VideoFormat::Mp4 => {
                if !ffmpeg_available() {
                    anyhow::bail!(
                        "{}: MP4 needs the ffmpeg program, which is not installed; write .png (animated) or a folder of PNGs",
                        out.display()
                    );
                }
                // Even dimensions for yuv420p.
                let child = std::process::Command::new("ffmpeg")
                    .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"])
                    .arg(format!("{}x{}", size.0, size.1))
                    .args(["-r", &fps.to_string(), "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart"])
                    .arg(out)
                    .stdin(std::process::Stdio::piped())
                    .spawn()
                    .map_err(|e| anyhow::anyhow!("ffmpeg: cannot start: {e}"))?;
                Self::Ffmpeg(child, out.to_owned())
            }
        })
    }

    fn push(&mut self, k: usize, img: &Image) -> anyhow::Result<()> {
        match self {
            Self::Apng(w, _) => w.write_image_data(&img.rgba)?,
            Self::Sequence(dir, files) => {
                let path = dir.join(format!("frame_{k:04}.png"));
                img.write_png(&path).map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
                files.push(path);
            }
            Self::Ffmpeg(child, _) => {
                let stdin = child.stdin.as_mut().ok_or_else(|| anyhow::anyhow!("ffmpeg: no input pipe"))?;
                stdin.write_all(&img.rgba).map_err(|e| anyhow::anyhow!("ffmpeg: {e}"))?;
            }
        }
        Ok(())
    }

    fn finish(self) -> anyhow::Result<Vec<PathBuf>> {
        match self {
            Self::Apng(w, path) => {
                w.finish()?;
                Ok(vec![path])
            }
            Self::Sequence(_, files) => Ok(files),
            Self::Ffmpeg(mut child, path) => {
                drop(child.stdin.take());
                let status = child.wait()?;
                anyhow::ensure!(status.success(), "ffmpeg failed ({status}) writing {}", path.display());
                Ok(vec![path])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_output_path_picks_the_format() {
        assert_eq!(VideoFormat::of(Path::new("run.png")), Ok(VideoFormat::AnimatedPng));
        assert_eq!(VideoFormat::of(Path::new("run.MP4")), Ok(VideoFormat::Mp4));
        assert_eq!(VideoFormat::of(Path::new("frames/")), Ok(VideoFormat::PngSequence));
        assert_eq!(VideoFormat::of(Path::new("frames")), Ok(VideoFormat::PngSequence));
        let e = VideoFormat::of(Path::new("run.avi")).expect_err("avi");
        assert!(e.contains("run.avi") && e.contains(".mp4"), "{e}");
    }
}
