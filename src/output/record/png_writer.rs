//! PNG writer threads for the recorder: frames' pixels arrive through a bounded channel, are
//! encoded (fast compression) and written whole by [`crate::output::png::write_png`]; the pixel
//! buffers go back to the render loop for reuse, so a frame costs no allocation.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};

use super::frame_file_name;
use crate::output::png::write_png;
use crate::output::OutputError;

/// One frame to write.
struct Job {
    frame: usize,
    rgba: Vec<u8>,
}

/// The worker threads and the channels to and from them.
pub(super) struct PngWriter {
    jobs: Option<SyncSender<Job>>,
    /// Pixel buffers handed back by the workers, reused for later frames.
    spare: Receiver<Vec<u8>>,
    workers: Vec<std::thread::JoinHandle<Result<usize, OutputError>>>,
    failed: Arc<AtomicBool>,
}

impl PngWriter {
    /// Starts `workers` threads writing `width` × `height` frames into `dir`.
    pub(super) fn start(dir: &Path, width: u32, height: u32, workers: usize) -> Self {
        let (jobs_tx, jobs_rx) = mpsc::sync_channel::<Job>(workers + 1);
        let (spare_tx, spare_rx) = mpsc::channel::<Vec<u8>>();
        let jobs_rx = Arc::new(Mutex::new(jobs_rx));
        let failed = Arc::new(AtomicBool::new(false));
        let handles = (0..workers)
            .map(|_| {
                let jobs = Arc::clone(&jobs_rx);
                let spare = spare_tx.clone();
                let failed = Arc::clone(&failed);
                let dir = dir.to_path_buf();
                std::thread::spawn(move || {
                    let mut written = 0usize;
                    let mut rgb = Vec::new();
                    loop {
                        let job = match jobs.lock() {
                            Ok(rx) => rx.recv(),
                            Err(_) => return Err(OutputError::Worker),
                        };
                        let Ok(job) = job else { return Ok(written) };
                        let path = dir.join(frame_file_name(job.frame));
                        if let Err(e) = write_png(&path, &job.rgba, &mut rgb, width, height) {
                            failed.store(true, Ordering::SeqCst);
                            return Err(e);
                        }
                        written += 1;
                        let _ = spare.send(job.rgba);
                    }
                })
            })
            .collect();
        PngWriter { jobs: Some(jobs_tx), spare: spare_rx, workers: handles, failed }
    }
    /// True once a worker has failed (the recording stops and reports its error).
    pub(super) fn failed(&self) -> bool {
        self.failed.load(Ordering::SeqCst)
    }

    /// A pixel buffer to fill: a returned one when available.
    pub(super) fn buffer(&self) -> Vec<u8> {
        self.spare.try_recv().unwrap_or_default()
    }

    /// Queues frame `frame` (blocks while the workers are busy).
    pub(super) fn send(&self, frame: usize, rgba: Vec<u8>) -> Result<(), OutputError> {
        match &self.jobs {
            Some(tx) => tx.send(Job { frame, rgba }).map_err(|_| OutputError::Worker),
            None => Err(OutputError::Worker),
        }
    }

    /// Waits for every queued frame; the number written, or the first error.
    pub(super) fn join(mut self) -> Result<usize, OutputError> {
        self.jobs = None;
        let mut total = 0;
        let mut first_err = None;
        for h in self.workers.drain(..) {
            match h.join() {
                Ok(Ok(n)) => total += n,
                Ok(Err(e)) => {
                    first_err.get_or_insert(e);
                }
                Err(_) => {
                    first_err.get_or_insert(OutputError::Worker);
                }
            }
        }
        match first_err {
            Some(e) => Err(e),
            None => Ok(total),
        }
    }
}
