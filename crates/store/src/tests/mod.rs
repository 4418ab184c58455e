//! Round-trip tests: write with [`RunWriter`] / [`write_table_file`], read back with
//! [`RunReader`]. Error cases are in `errors.rs`; the h5py cross-check lives in the
//! crate's `tests/h5py.rs`.

use std::path::{Path, PathBuf};

use crate::*;

mod errors;
mod uncompressed;

pub(super) const SAMPLES: usize = 10_007;
pub(super) const CHUNK: usize = 1000;

pub(super) fn root() -> RootAttributes {
    RootAttributes {
        software: "bitbounce".into(),
        version: "0.1.0".into(),
        config: "[bit]\nradius = 0.1 # m\nnote = \"µm-level\"\n".into(),
    }
}

pub(super) fn specs() -> Vec<SeriesSpec> {
    vec![
        SeriesSpec { path: "/forces/wob".into(), units: "N".into(), dtype: SeriesType::F64, attributes: vec![] },
        SeriesSpec {
            path: "/probes/top/displacement".into(),
            units: "m".into(),
            dtype: SeriesType::F64,
            attributes: vec![
                ("depth".into(), AttrValue::F64(254.0)),
                ("node".into(), AttrValue::U64(12)),
                ("offset".into(), AttrValue::I64(-3)),
                ("label".into(), AttrValue::Str("top µ".into())),
                ("surface".into(), AttrValue::Bool(true)),
            ],
        },
        SeriesSpec { path: "/contact/bit".into(), units: "1".into(), dtype: SeriesType::U8, attributes: vec![] },
    ]
}

pub(super) fn row(i: usize) -> [f64; 3] {
    let x = i as f64;
    [x * 0.5, (x * 0.01).sin() * 1e-3 + 1e-300, f64::from(i % 3 == 0)]
}

/// Writes the standard 3-series run and returns its final path.
pub(super) fn write_run(dir: &Path, status: RunStatus, samples: usize) -> PathBuf {
    let final_path = dir.join("run.h5");
    let mut w = RunWriter::create(&final_path, &root(), &specs(), CHUNK).expect("create");
    for i in 0..samples {
        w.push(&row(i)).expect("push");
    }
    assert_eq!(w.len(), samples);
    w.write_array("/mesh/x", "m", &[0.0, 9.5, 19.0]).expect("array");
    w.write_group_attributes(
        "/summary",
        &[("max_wob".into(), AttrValue::F64(12.5)), ("steps".into(), AttrValue::U64(samples as u64))],
    )
    .expect("group attrs");
    let out = w.finish(status).expect("finish");
    assert_eq!(out, final_path);
    assert!(out.is_file());
    assert!(!partial_path(&final_path).exists(), ".partial left behind");
    out
}

#[test]
fn run_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_run(dir.path(), RunStatus::Complete, SAMPLES);
    let r = RunReader::open(&path).unwrap();

    assert_eq!(r.root_attribute("status").unwrap(), "complete");
    assert_eq!(r.root_attribute("software").unwrap(), "bitbounce");
    assert_eq!(r.root_attribute("version").unwrap(), "0.1.0");
    assert_eq!(r.root_attribute("config").unwrap(), root().config);

    let wob = r.series_f64("/forces/wob").unwrap();
    let disp = r.series_f64("/probes/top/displacement").unwrap();
    let bit = r.series_f64("/contact/bit").unwrap();
    assert_eq!((wob.len(), disp.len(), bit.len()), (SAMPLES, SAMPLES, SAMPLES));
    for i in 0..SAMPLES {
        let expected = row(i);
        assert_eq!(wob[i].to_bits(), expected[0].to_bits(), "wob[{i}]");
        assert_eq!(disp[i].to_bits(), expected[1].to_bits(), "disp[{i}]");
        assert_eq!(bit[i], expected[2], "bit[{i}]");
    }

    assert_eq!(r.units("/forces/wob").unwrap(), "N");
    assert_eq!(r.units("/probes/top/displacement").unwrap(), "m");
    assert_eq!(r.units("/contact/bit").unwrap(), "1");
    let d = "/probes/top/displacement";
    assert_eq!(r.attribute_f64(d, "depth").unwrap(), 254.0);
    assert_eq!(r.attribute(d, "node").unwrap(), AttrValue::U64(12));
    assert_eq!(r.attribute(d, "offset").unwrap(), AttrValue::I64(-3));
    assert_eq!(r.attribute(d, "label").unwrap(), AttrValue::Str("top µ".into()));
    assert_eq!(r.attribute(d, "surface").unwrap(), AttrValue::Bool(true));
    assert_eq!(r.attribute_f64(d, "node").unwrap(), 12.0);
    assert_eq!(r.attribute_f64(d, "surface").unwrap(), 1.0);

    assert_eq!(r.series_f64("/mesh/x").unwrap(), vec![0.0, 9.5, 19.0]);
    assert_eq!(r.units("/mesh/x").unwrap(), "m");
    assert_eq!(r.attribute_f64("/summary", "max_wob").unwrap(), 12.5);
    assert_eq!(r.attribute("/summary", "steps").unwrap(), AttrValue::U64(SAMPLES as u64));
    assert_eq!(r.group_attribute_names("/summary").unwrap(), vec!["max_wob", "steps"]);
    assert_eq!(r.group_attribute_names("/").unwrap(), vec!["config", "software", "status", "version"]);
    assert_eq!(r.dataset_paths().unwrap(), vec!["/contact/bit", "/forces/wob", "/mesh/x", "/probes/top/displacement"]);
}

#[test]
fn datasets_are_chunked_unfiltered_and_typed() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_run(dir.path(), RunStatus::Complete, 2500);
    let file = hdf5::File::open(&path).unwrap();
    for name in ["/forces/wob", "/contact/bit"] {
        let ds = file.dataset(name).unwrap();
        assert_eq!(ds.chunk(), Some(vec![CHUNK]), "{name}");
        assert!(ds.is_resizable(), "{name}");
        assert_eq!(ds.shape(), vec![2500], "{name}");
        // `create` writes Storage::RUN: unfiltered (the output bench's choice).
        assert_eq!(ds.filters(), vec![], "{name}");
    }
    let bit = file.dataset("/contact/bit").unwrap();
    assert_eq!(
        bit.dtype().unwrap().to_descriptor().unwrap(),
        hdf5::types::TypeDescriptor::Unsigned(hdf5::types::IntSize::U1)
    );
}

#[test]
fn interrupted_run_is_readable_and_marked() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_run(dir.path(), RunStatus::Interrupted, 1234);
    let r = RunReader::open(&path).unwrap();
    assert_eq!(r.root_attribute("status").unwrap(), "interrupted");
    let wob = r.series_f64("/forces/wob").unwrap();
    assert_eq!(wob.len(), 1234);
    assert_eq!(wob[1233], 1233.0 * 0.5);
}

#[test]
fn dropped_writer_leaves_partial_marked_running() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("crash.h5");
    let mut w = RunWriter::create(&final_path, &root(), &specs(), 100).unwrap();
    for i in 0..250 {
        w.push(&row(i)).unwrap();
    }
    drop(w);
    assert!(!final_path.exists());
    let r = RunReader::open(&partial_path(&final_path)).unwrap();
    assert_eq!(r.root_attribute("status").unwrap(), STATUS_RUNNING);
    // Only whole chunks were written.
    assert_eq!(r.series_f64("/forces/wob").unwrap().len(), 200);
}

#[test]
fn empty_run_and_zero_chunk_len() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("empty.h5");
    let mut w = RunWriter::create(&final_path, &root(), &specs(), 0).unwrap();
    assert!(w.is_empty());
    w.write_array("/mesh/none", "m", &[]).unwrap();
    let path = w.finish(RunStatus::Complete).unwrap();
    let r = RunReader::open(&path).unwrap();
    assert!(r.series_f64("/forces/wob").unwrap().is_empty());
    assert!(r.series_f64("/mesh/none").unwrap().is_empty());
    assert_eq!(r.units("/mesh/none").unwrap(), "m");

    let final_path = dir.path().join("one.h5");
    let mut w = RunWriter::create(&final_path, &root(), &specs(), 0).unwrap();
    for i in 0..5 {
        w.push(&row(i)).unwrap();
    }
    let path = w.finish(RunStatus::Complete).unwrap();
    let r = RunReader::open(&path).unwrap();
    assert_eq!(r.series_f64("/forces/wob").unwrap(), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
}

#[test]
fn u8_values_are_rounded_and_saturated() {
    let dir = tempfile::tempdir().unwrap();
    let spec = SeriesSpec { path: "/flag".into(), units: "1".into(), dtype: SeriesType::U8, attributes: vec![] };
    let mut w = RunWriter::create(&dir.path().join("u8.h5"), &root(), &[spec], 4).unwrap();
    for v in [0.0, 1.0, 0.4, 0.6, 300.0, -1.0, f64::NAN] {
        w.push(&[v]).unwrap();
    }
    let path = w.finish(RunStatus::Complete).unwrap();
    let got = RunReader::open(&path).unwrap().series_f64("/flag").unwrap();
    assert_eq!(got, vec![0.0, 1.0, 0.0, 1.0, 255.0, 0.0, 0.0]);
}

#[test]
fn table_file_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("sweep.h5");
    let freq: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.1).collect();
    let amp: Vec<f64> = freq.iter().map(|f| 1.0 / (1.0 + f * f)).collect();
    let columns = [
        Column { path: "/sweep/frequency".into(), units: "Hz".into(), values: freq.clone() },
        Column { path: "/sweep/amplitude".into(), units: "m".into(), values: amp.clone() },
    ];
    let groups = [(
        "/sweep".to_string(),
        vec![("peak_hz".to_string(), AttrValue::F64(0.0)), ("modes".into(), AttrValue::U64(3))],
    )];
    let out = write_table_file(&final_path, &root(), &columns, &groups).unwrap();
    assert_eq!(out, final_path);
    assert!(!partial_path(&final_path).exists());

    let r = RunReader::open(&out).unwrap();
    assert_eq!(r.root_attribute("status").unwrap(), "complete");
    assert_eq!(r.root_attribute("config").unwrap(), root().config);
    assert_eq!(r.series_f64("/sweep/frequency").unwrap(), freq);
    assert_eq!(r.series_f64("/sweep/amplitude").unwrap(), amp);
    assert_eq!(r.units("/sweep/frequency").unwrap(), "Hz");
    assert_eq!(r.units("/sweep/amplitude").unwrap(), "m");
    assert_eq!(r.attribute_f64("/sweep", "modes").unwrap(), 3.0);
    assert_eq!(r.group_attribute_names("/sweep").unwrap(), vec!["modes", "peak_hz"]);
    assert_eq!(r.dataset_paths().unwrap(), vec!["/sweep/amplitude", "/sweep/frequency"]);

    // A failing table leaves nothing behind.
    let bad = [Column { path: "nope".into(), units: "1".into(), values: vec![] }];
    let bad_path = dir.path().join("bad.h5");
    assert!(write_table_file(&bad_path, &root(), &bad, &[]).is_err());
    assert!(!bad_path.exists() && !partial_path(&bad_path).exists());
}

#[test]
fn partial_path_appends_suffix() {
    assert_eq!(partial_path(Path::new("/a/run.h5")), PathBuf::from("/a/run.h5.partial"));
    assert_eq!(partial_path(Path::new("run")), PathBuf::from("run.partial"));
}

#[test]
fn error_is_send_sync_static() {
    fn check<T: Send + Sync + 'static + std::error::Error>() {}
    check::<StoreError>();
    fn send<T: Send>() {}
    send::<RunWriter>();
    send::<RunReader>();
}

/// Counts heap allocations made by the current thread (tests run on several threads).
mod alloc_count {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static COUNT: Cell<u64> = const { Cell::new(0) };
    }

    pub struct Counting;

    // SAFETY: forwards to the system allocator; only adds a thread-local counter.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            // SAFETY: same contract as the caller's.
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            // SAFETY: same contract as the caller's.
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            // SAFETY: same contract as the caller's.
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static ALLOC: Counting = Counting;

    pub fn count() -> u64 {
        COUNT.with(Cell::get)
    }
}

#[test]
fn push_does_not_allocate_between_flushes() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = RunWriter::create(&dir.path().join("alloc.h5"), &root(), &specs(), CHUNK).unwrap();
    let rows: Vec<[f64; 3]> = (0..CHUNK - 1).map(row).collect();
    let before = alloc_count::count();
    let probe = vec![0u8; 16];
    assert!(alloc_count::count() > before, "allocation counter is not counting");
    drop(probe);
    let before = alloc_count::count();
    for r in &rows {
        w.push(r).unwrap();
    }
    assert_eq!(alloc_count::count() - before, 0, "push allocated");
    w.push(&row(CHUNK)).unwrap(); // this one fills and appends the chunk
    assert_eq!(w.len(), CHUNK);
    w.finish(RunStatus::Complete).unwrap();
}

/// Through a [`BackgroundWriter`] (blocks of 333 rows, not a divisor of the
/// chunk or the sample count) the file holds the same samples, bit for
/// bit, as written directly; a row of the wrong length is refused at once.
#[test]
fn background_writer_writes_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("background.h5");
    let writer = RunWriter::create(&final_path, &root(), &specs(), CHUNK).expect("create");
    let mut background = BackgroundWriter::spawn(writer, 333);
    for i in 0..SAMPLES {
        background.push(&row(i)).expect("push");
    }
    assert!(matches!(background.push(&[1.0]), Err(StoreError::RowLength { expected: 3, got: 1, .. })));
    let (writer, result) = background.finish();
    result.expect("no write error");
    let writer = writer.expect("the writer comes back");
    assert_eq!(writer.len(), SAMPLES);
    let path = writer.finish(RunStatus::Complete).expect("finish");
    let r = RunReader::open(&path).unwrap();
    let (wob, bit) = (r.series_f64("/forces/wob").unwrap(), r.series_f64("/contact/bit").unwrap());
    assert_eq!((wob.len(), bit.len()), (SAMPLES, SAMPLES));
    for i in 0..SAMPLES {
        assert_eq!(wob[i].to_bits(), row(i)[0].to_bits(), "wob[{i}]");
        assert_eq!(bit[i], row(i)[2], "bit[{i}]");
    }
}

/// [`RunWriter::push_rows`] (what the writer thread does with a block)
/// stores what [`RunWriter::push`] of each row stores, bit for bit, for
/// every series type (an `F32` series rounded, a `U8` one rounded and
/// saturated, NaN 0, half away from zero), with blocks that straddle the chunks (7 and 1500
/// rows against chunks of 1000); a block that is not whole rows is refused.
#[test]
fn push_rows_stores_what_push_stores() {
    let dir = tempfile::tempdir().unwrap();
    let mut specs = specs();
    specs[1].dtype = SeriesType::F32;
    let odd = |i: usize| {
        let mut r = row(i);
        // Beyond a byte, negative, NaN and a half: the U8 column's rounding and saturation.
        r[2] = [r[2], 300.0, -2.0, f64::NAN, 2.5][i % 5];
        r
    };
    let by_row = dir.path().join("rows.h5");
    let mut w = RunWriter::create(&by_row, &root(), &specs, CHUNK).unwrap();
    for i in 0..SAMPLES {
        w.push(&odd(i)).unwrap();
    }
    w.finish(RunStatus::Complete).unwrap();
    let by_block = dir.path().join("blocks.h5");
    let mut w = RunWriter::create(&by_block, &root(), &specs, CHUNK).unwrap();
    let all: Vec<f64> = (0..SAMPLES).flat_map(odd).collect();
    assert!(matches!(w.push_rows(&all[..4]), Err(StoreError::RowLength { expected: 3, got: 1, .. })));
    let (mut start, mut sizes) = (0, [7, 1500].iter().cycle());
    while start < SAMPLES {
        let end = (start + sizes.next().unwrap()).min(SAMPLES);
        w.push_rows(&all[3 * start..3 * end]).unwrap();
        start = end;
    }
    w.push_rows(&[]).unwrap();
    assert_eq!(w.len(), SAMPLES);
    w.finish(RunStatus::Complete).unwrap();
    let (a, b) = (RunReader::open(&by_row).unwrap(), RunReader::open(&by_block).unwrap());
    for spec in &specs {
        let (x, y) = (a.series_f64(&spec.path).unwrap(), b.series_f64(&spec.path).unwrap());
        assert_eq!(x.len(), SAMPLES, "{}", spec.path);
        assert!(x.iter().zip(&y).all(|(x, y)| x.to_bits() == y.to_bits()), "{} differs", spec.path);
    }
    let bit = b.series_f64("/contact/bit").unwrap();
    assert_eq!(&bit[..5], &[1.0, 255.0, 0.0, 0.0, 3.0]);
}

/// `create_with` applies the filter asked (shuffle then deflate, in that
/// order in the pipeline) to the series, and an `F32` series stores the
/// nearest f32 to each f64 pushed, read back exactly.
#[test]
fn storage_filters_and_single_precision_series() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f32.h5");
    let mut specs = specs();
    specs[1].dtype = SeriesType::F32;
    let storage = Storage { chunk_len: 64, compression: Compression::Deflate { level: 1, shuffle: true } };
    let mut w = RunWriter::create_with(&path, &root(), &specs, storage).unwrap();
    for i in 0..SAMPLES {
        w.push(&row(i)).unwrap();
    }
    w.finish(RunStatus::Complete).unwrap();
    let file = hdf5::File::open(&path).unwrap();
    let ds = file.dataset("/probes/top/displacement").unwrap();
    assert_eq!(ds.chunk(), Some(vec![64]));
    if hdf5::filters::deflate_available() {
        assert_eq!(ds.filters(), vec![hdf5::filters::Filter::Shuffle, hdf5::filters::Filter::deflate(1)]);
    }
    assert_eq!(
        ds.dtype().unwrap().to_descriptor().unwrap(),
        hdf5::types::TypeDescriptor::Float(hdf5::types::FloatSize::U4)
    );
    drop((ds, file));
    let r = RunReader::open(&path).unwrap();
    let (wob, top) = (r.series_f64("/forces/wob").unwrap(), r.series_f64("/probes/top/displacement").unwrap());
    for i in 0..SAMPLES {
        assert_eq!(wob[i].to_bits(), row(i)[0].to_bits(), "f64 series, sample {i}");
        // 1e-300 is below f32's range: it rounds to 0 there.
        assert_eq!(top[i].to_bits(), f64::from(row(i)[1] as f32).to_bits(), "f32 series, sample {i}");
    }
    assert_ne!(top[1], row(1)[1], "single precision does round");
}
