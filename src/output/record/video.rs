//! `record --gif` and `record --mp4`: the frames, in order, into one file, encoded on a worker
//! thread fed through a bounded channel (as the PNG writers are) while the GPU renders the next
//! frames. A GIF is encoded here ([`crate::output::gif`]) and written whole or not at all
//! ([`OutputFile`]); an MP4 is encoded by `ffmpeg` (H.264, yuv420p) reading raw RGBA on its
//! standard input and writing a temporary beside the output, renamed into place when it
//! succeeded. Without `ffmpeg` on PATH, `--mp4` fails before anything is rendered.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::Arc;

use crate::output::atomic::{Destination, OutputFile};
use crate::output::gif::GifWriter;
use crate::output::{temporaries, OutputError};

/// A video output of `record`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Video {
    /// An animated GIF at this path.
    Gif(PathBuf),
    /// An H.264 MP4 at this path, through `ffmpeg`.
    Mp4(PathBuf),
}

impl Video {
    /// The output path.
    pub fn path(&self) -> &Path {
        match self {
            Video::Gif(p) | Video::Mp4(p) => p,
        }
    }
}

/// Where frames are encoded.
enum Encoder {
    Gif(GifWriter<OutputFile>),
    Mp4(Ffmpeg),
}

/// An `ffmpeg` process writing `temp`, to be renamed to `target`.
struct Ffmpeg {
    /// The process (taken when it is waited for).
    child: Option<Child>,
    path: PathBuf,
    temp: PathBuf,
    target: PathBuf,
}

/// The one line `--mp4` says when `ffmpeg` is missing.
pub const NO_FFMPEG: &str =
    "--mp4 needs ffmpeg on PATH (Debian: apt-get install ffmpeg); --gif or PNG frames (--out DIR) need nothing more";

/// True when `ffmpeg` runs.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

impl Ffmpeg {
    fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<Ffmpeg, OutputError> {
        let fail = |source| OutputError::Write { path: path.to_path_buf(), source };
        let target = match Destination::of(path).map_err(fail)? {
            Destination::Replace { target } => target,
            Destination::Direct { .. } => {
                return Err(OutputError::InvalidOptions {
                    what: "record",
                    message: format!("{}: an MP4 is written to a regular file", path.display()),
                })
            }
        };
        let (temp, file) = temporaries::create(&target).map_err(fail)?;
        drop(file);
        let child = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}"), "-i", "-"])
            // H.264 needs even sides: pad by a pixel where a side is odd.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
            .args(["-movflags", "+faststart", "-f", "mp4"])
            .arg(&temp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn();
        match child {
            Ok(child) => Ok(Ffmpeg { child: Some(child), path: path.to_path_buf(), temp, target }),
            Err(e) => {
                temporaries::discard(&temp);
                Err(if e.kind() == std::io::ErrorKind::NotFound {
                    OutputError::MissingTool { message: NO_FFMPEG.into() }
                } else {
                    fail(e)
                })
            }
        }
    }

    fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        let written = self.child.as_mut().and_then(|c| c.stdin.as_mut()).map(|stdin| stdin.write_all(rgba));
        match written {
            Some(Ok(())) => Ok(()),
            // ffmpeg stopped: its own message says why.
            _ => Err(self.wait_failed()),
        }
    }

    /// Waits for ffmpeg (its input closed) and returns its exit status and error output.
    fn wait(&mut self) -> Result<(std::process::ExitStatus, String), OutputError> {
        let Some(mut child) = self.child.take() else {
            return Err(OutputError::Encode {
                path: self.path.clone(),
                message: "ffmpeg was already waited for".into(),
            });
        };
        drop(child.stdin.take());
        let out = child.wait_with_output().map_err(|source| OutputError::Write { path: self.path.clone(), source })?;
        let lines: Vec<String> = String::from_utf8_lossy(&out.stderr)
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(String::from)
            .collect();
        Ok((out.status, lines.join("; ")))
    }

    /// The error of an ffmpeg that stopped early, with its message; the temporary is removed.
    fn wait_failed(&mut self) -> OutputError {
        let e = match self.wait() {
            Ok((status, message)) => OutputError::Encode {
                path: self.path.clone(),
                message: format!("ffmpeg stopped ({status}): {message}"),
            },
            Err(e) => e,
        };
        temporaries::discard(&self.temp);
        e
    }

    fn finish(mut self) -> Result<(), OutputError> {
        let (status, message) = match self.wait() {
            Ok(r) => r,
            Err(e) => {
                temporaries::discard(&self.temp);
                return Err(e);
            }
        };
        if !status.success() {
            temporaries::discard(&self.temp);
            return Err(OutputError::Encode {
                path: self.path,
                message: format!("ffmpeg failed ({status}): {message}"),
            });
        }
        temporaries::rename_into_place(&self.temp, &self.target)
            .map_err(|source| OutputError::Write { path: self.path.clone(), source })
    }
}

impl Encoder {
    fn start(video: &Video, width: u32, height: u32, fps: f64) -> Result<Encoder, OutputError> {
        match video {
            Video::Gif(path) => {
                let file = OutputFile::create(path)?;
                let w = GifWriter::new(file, width, height, fps)
                    .map_err(|message| OutputError::InvalidOptions { what: "record", message })?;
                Ok(Encoder::Gif(w))
            }
            Video::Mp4(path) => Ok(Encoder::Mp4(Ffmpeg::start(path, width, height, fps)?)),
        }
    }

    fn push(&mut self, path: &Path, rgba: &mut [u8]) -> Result<(), OutputError> {
        match self {
            Encoder::Gif(w) => {
                w.push(rgba).map_err(|message| OutputError::Encode { path: path.to_path_buf(), message })
            }
            Encoder::Mp4(f) => f.push(rgba),
        }
    }

    fn finish(self, path: &Path) -> Result<(), OutputError> {
        match self {
            Encoder::Gif(w) => {
                w.finish().map_err(|message| OutputError::Encode { path: path.to_path_buf(), message })?.commit()
            }
            Encoder::Mp4(f) => f.finish(),
        }
    }
}

/// The encoding thread and the channels to and from it.
pub(super) struct VideoWriter {
    jobs: Option<SyncSender<Vec<u8>>>,
    spare: Receiver<Vec<u8>>,
    worker: Option<std::thread::JoinHandle<Result<usize, OutputError>>>,
    failed: Arc<AtomicBool>,
}

impl VideoWriter {
    /// Opens the output (starting `ffmpeg` for an MP4) and the encoding thread.
    pub(super) fn start(video: &Video, width: u32, height: u32, fps: f64) -> Result<VideoWriter, OutputError> {
        let mut encoder = Encoder::start(video, width, height, fps)?;
        let (jobs_tx, jobs_rx) = mpsc::sync_channel::<Vec<u8>>(2);
        let (spare_tx, spare_rx) = mpsc::channel::<Vec<u8>>();
        let failed = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&failed);
        let path = video.path().to_path_buf();
        let worker = std::thread::Builder::new()
            .name("nhsim video".into())
            .spawn(move || {
                let mut written = 0usize;
                for mut rgba in jobs_rx {
                    if let Err(e) = encoder.push(&path, &mut rgba) {
                        flag.store(true, Ordering::SeqCst);
                        return Err(e);
                    }
                    written += 1;
                    let _ = spare_tx.send(rgba);
                }
                encoder.finish(&path)?;
                Ok(written)
            })
            .map_err(|source| OutputError::Write { path: video.path().to_path_buf(), source })?;
        Ok(VideoWriter { jobs: Some(jobs_tx), spare: spare_rx, worker: Some(worker), failed })
    }

    /// True once encoding has failed.
    pub(super) fn failed(&self) -> bool {
        self.failed.load(Ordering::SeqCst)
    }

    /// A pixel buffer to fill: a returned one when available.
    pub(super) fn buffer(&self) -> Vec<u8> {
        self.spare.try_recv().unwrap_or_default()
    }

    /// Queues the next frame (blocks while the encoder is busy).
    pub(super) fn send(&self, rgba: Vec<u8>) -> Result<(), OutputError> {
        match &self.jobs {
            Some(tx) => tx.send(rgba).map_err(|_| OutputError::Worker),
            None => Err(OutputError::Worker),
        }
    }

    /// Ends the input, waits for the file and returns the frames written.
    pub(super) fn join(mut self) -> Result<usize, OutputError> {
        drop(self.jobs.take());
        match self.worker.take().map(|w| w.join()) {
            Some(Ok(r)) => r,
            _ => Err(OutputError::Worker),
        }
    }
}
