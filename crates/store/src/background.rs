//! A [`RunWriter`] on a thread of its own. Samples are handed over in
//! blocks through a bounded channel, so the HDF5 appends (and a filter's
//! compression, when one is chosen) overlap the simulation on another
//! core. The file is
//! the same, sample for sample; the writer comes back for the final
//! attributes and [`RunWriter::finish`]. If no thread can be started the
//! writer works inline, as before.

use crate::{RunWriter, StoreError};
use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Values (f64) in flight between the simulation and the writer thread,
/// at most: the simulation waits only when the writer falls this far
/// behind. 8 MiB: 55 000 samples of the feet string's 19 series, some
/// 80 ms of its stepping at 1 ms samples, against the writer's longest
/// stalls seen, a `pwrite` into the page cache of tens of ms on a loaded
/// machine; with two blocks of 512 rows in flight (before) the stepper
/// waited on them.
/// What is queued when a run stops is written (unfiltered: at memory
/// speed) before the file closes.
const VALUES_IN_FLIGHT: usize = 1 << 20;

/// Blocks in flight for blocks of `block_len` values: [`VALUES_IN_FLIGHT`]
/// worth, and 2 to 256.
fn blocks_in_flight(block_len: usize) -> usize {
    (VALUES_IN_FLIGHT / block_len.max(1)).clamp(2, 256)
}

/// What the writer thread returns: the writer, and the first error it met
/// (`None`: it never received the writer).
type Outcome = Option<(RunWriter, Result<(), StoreError>)>;

/// What goes to the writer thread: rows, or a request to make them durable.
enum Message {
    Block(Vec<f64>),
    /// One `/profiles` snapshot ([`RunWriter::push_profile`]).
    Profile(Vec<f64>),
    Events(Vec<f64>),
    /// [`RunWriter::sync`], answered with the samples written so far.
    Sync(SyncSender<Result<(usize, Vec<f64>), StoreError>>),
}

/// A run writer fed from the simulation thread, writing on its own.
pub struct BackgroundWriter {
    path: PathBuf,
    width: usize,
    rows_per_block: usize,
    /// Rows of the block being filled, row-major.
    block: Vec<f64>,
    mode: Mode,
}

enum Mode {
    Threaded {
        sender: SyncSender<Message>,
        /// Emptied blocks coming back for reuse: no allocation once running.
        spares: Receiver<Vec<f64>>,
        worker: JoinHandle<Outcome>,
    },
    /// No thread could be started: the writer works on the caller's thread.
    Inline(RunWriter),
    /// The thread stopped on an error (its writer back, if it did not
    /// panic): nothing more is written.
    Failed(Option<RunWriter>),
}

impl BackgroundWriter {
    /// Moves `writer` to a thread of its own; rows are handed over
    /// `rows_per_block` at a time (at least 1).
    pub fn spawn(writer: RunWriter, rows_per_block: usize) -> Self {
        let (path, width, rows_per_block) =
            (writer.partial_path().to_path_buf(), writer.width(), rows_per_block.max(1));
        let in_flight = blocks_in_flight(rows_per_block * width);
        let (sender, blocks) = sync_channel::<Message>(in_flight);
        let (spare_sender, spares) = sync_channel::<Vec<f64>>(in_flight + 1);
        // The writer goes over once the thread exists, so a failed spawn keeps it here.
        let (handoff, arrival) = sync_channel::<RunWriter>(1);
        let spawned = std::thread::Builder::new().name("bitbounce-writer".into()).spawn(move || {
            let mut writer = arrival.recv().ok()?;
            for message in blocks {
                let mut block = match message {
                    Message::Block(block) => block,
                    Message::Profile(snapshot) => {
                        // The rows before it first: the file's order is the run's.
                        if let Err(error) = writer.push_profile(&snapshot) {
                            return Some((writer, Err(error)));
                        }
                        continue;
                    }
                    Message::Events(rows) => {
                        if let Err(error) = writer.push_events(&rows) {
                            return Some((writer, Err(error)));
                        }
                        continue;
                    }
                    Message::Sync(reply) => {
                        let synced = writer.sync();
                        let failed = synced.is_err();
                        let _ = reply.send(synced);
                        if failed {
                            let path = writer.partial_path().to_path_buf();
                            return Some((writer, Err(StoreError::WriterStopped { path })));
                        }
                        continue;
                    }
                };
                if let Err(error) = writer.push_rows(&block) {
                    return Some((writer, Err(error)));
                }
                block.clear();
                // Spares are an optimisation: a full return queue just drops the block.
                let _ = spare_sender.try_send(block);
            }
            Some((writer, Ok(())))
        });
        let mode = match spawned {
            Ok(worker) => match handoff.send(writer) {
                Ok(()) => Mode::Threaded { sender, spares, worker },
                Err(returned) => Mode::Inline(returned.0),
            },
            Err(_) => Mode::Inline(writer),
        };
        BackgroundWriter { path, width, rows_per_block, block: Vec::with_capacity(rows_per_block * width), mode }
    }

    /// Number of series, the length of a row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Appends one sample (as [`RunWriter::push`]). An error of the writer
    /// thread comes back here, a block or two after it happened, or from
    /// [`Self::finish`]; after it nothing more is written (later pushes fail
    /// with [`StoreError::WriterStopped`]), but `finish` still gives the
    /// writer back to close the file.
    pub fn push(&mut self, row: &[f64]) -> Result<(), StoreError> {
        if row.len() != self.width {
            return Err(StoreError::RowLength { path: self.path.clone(), expected: self.width, got: row.len() });
        }
        match &mut self.mode {
            Mode::Inline(writer) => writer.push(row),
            Mode::Failed(_) => Err(StoreError::WriterStopped { path: self.path.clone() }),
            Mode::Threaded { .. } => {
                self.block.extend_from_slice(row);
                if self.block.len() == self.rows_per_block * self.width {
                    self.hand_over()?;
                }
                Ok(())
            }
        }
    }

    /// Sends the filled block to the writer thread and takes a spare one;
    /// if the thread has stopped, takes its writer back and reports why.
    fn hand_over(&mut self) -> Result<(), StoreError> {
        let Mode::Threaded { sender, spares, .. } = &self.mode else {
            return Ok(());
        };
        let spare = spares.try_recv().unwrap_or_else(|_| Vec::with_capacity(self.rows_per_block * self.width));
        let block = std::mem::replace(&mut self.block, spare);
        if sender.send(Message::Block(block)).is_ok() {
            return Ok(());
        }
        // The thread ended early: it met an error (its writer comes back) or panicked.
        let stopped = StoreError::WriterStopped { path: self.path.clone() };
        let Mode::Threaded { worker, .. } = std::mem::replace(&mut self.mode, Mode::Failed(None)) else {
            return Err(stopped);
        };
        match worker.join() {
            Ok(Some((writer, result))) => {
                self.mode = Mode::Failed(Some(writer));
                result.and(Err(stopped))
            }
            _ => Err(stopped),
        }
    }

    /// [`RunWriter::sync`] once every row pushed so far has reached the
    /// writer (waits for the thread): the samples durable in the file and
    /// the rows still buffered. For a checkpoint.
    pub fn sync(&mut self) -> Result<(usize, Vec<f64>), StoreError> {
        if !self.block.is_empty() {
            self.hand_over()?;
        }
        match &mut self.mode {
            Mode::Inline(writer) => writer.sync(),
            Mode::Failed(_) => Err(StoreError::WriterStopped { path: self.path.clone() }),
            Mode::Threaded { sender, .. } => {
                let (reply, answer) = sync_channel(1);
                if sender.send(Message::Sync(reply)).is_err() {
                    return self.stopped_thread();
                }
                match answer.recv() {
                    Ok(result) => result,
                    Err(_) => self.stopped_thread(),
                }
            }
        }
    }

    /// The thread ended early: takes its writer back and reports why.
    fn stopped_thread<T>(&mut self) -> Result<T, StoreError> {
        let stopped = StoreError::WriterStopped { path: self.path.clone() };
        let Mode::Threaded { worker, .. } = std::mem::replace(&mut self.mode, Mode::Failed(None)) else {
            return Err(stopped);
        };
        match worker.join() {
            Ok(Some((writer, result))) => {
                self.mode = Mode::Failed(Some(writer));
                result.and(Err(stopped))
            }
            _ => Err(stopped),
        }
    }

    /// Sends `message` to the writer thread after the rows pushed before it
    /// (handed over first, so the file keeps the run's order).
    fn send_after_rows(&mut self, message: Message) -> Result<(), StoreError> {
        if !self.block.is_empty() {
            self.hand_over()?;
        }
        let Mode::Threaded { sender, .. } = &self.mode else {
            return Err(StoreError::WriterStopped { path: self.path.clone() });
        };
        if sender.send(message).is_ok() {
            Ok(())
        } else {
            self.stopped_thread()
        }
    }

    /// Appends one `/profiles` snapshot (as [`RunWriter::push_profile`]),
    /// after the rows pushed before it.
    pub fn push_profile(&mut self, snapshot: &[f64]) -> Result<(), StoreError> {
        match &mut self.mode {
            Mode::Inline(writer) => writer.push_profile(snapshot),
            Mode::Failed(_) => Err(StoreError::WriterStopped { path: self.path.clone() }),
            Mode::Threaded { .. } => self.send_after_rows(Message::Profile(snapshot.to_vec())),
        }
    }

    /// Hands over the last rows, waits for the thread and gives the writer
    /// back, every row pushed, with the first error met on the way (`None`
    /// if the thread panicked).
    /// Appends event rows (row-major) in the run's order, after the rows before them.
    pub fn push_events(&mut self, rows: &[f64]) -> Result<(), StoreError> {
        match &mut self.mode {
            Mode::Inline(writer) => writer.push_events(rows),
            Mode::Failed(_) => Err(StoreError::WriterStopped { path: self.path.clone() }),
            Mode::Threaded { .. } => self.send_after_rows(Message::Events(rows.to_vec())),
        }
    }

    /// Hands over the last rows, waits for the thread and gives the writer
    /// back, every row pushed, with the first error met on the way (`None`
    /// if the thread panicked).
    pub fn finish(mut self) -> (Option<RunWriter>, Result<(), StoreError>) {
        let handed = if self.block.is_empty() { Ok(()) } else { self.hand_over() };
        let stopped = || StoreError::WriterStopped { path: self.path.clone() };
        match self.mode {
            Mode::Threaded { sender, worker, .. } => {
                drop(sender);
                match worker.join() {
                    Ok(Some((writer, result))) => (Some(writer), handed.and(result)),
                    _ => (None, Err(stopped())),
                }
            }
            Mode::Inline(writer) => (Some(writer), handed),
            Mode::Failed(writer) => (writer, handed.and(Err(stopped()))),
        }
    }
}
