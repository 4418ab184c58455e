//! Error cases: every failure names the file (and object) concerned.

use super::{root, specs, write_run, CHUNK};
use crate::*;

#[test]
fn missing_directory_error_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("no/such/dir/run.h5");
    let err = RunWriter::create(&final_path, &root(), &specs(), CHUNK).err().expect("must fail");
    let msg = err.to_string();
    assert!(msg.contains(&partial_path(&final_path).display().to_string()), "{msg}");
    assert!(matches!(err, StoreError::Io { .. }), "{err:?}");
}

#[test]
fn unwritable_directory_error_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    // A regular file as the "directory": fails even for root.
    let not_a_dir = dir.path().join("plain-file");
    std::fs::write(&not_a_dir, b"x").unwrap();
    let final_path = not_a_dir.join("run.h5");
    let err = RunWriter::create(&final_path, &root(), &specs(), CHUNK).err().expect("must fail");
    assert!(err.to_string().contains(&final_path.display().to_string()), "{err}");

    // A read-only directory: only meaningful when not running as root.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let probe = ro.join("probe");
        if std::fs::write(&probe, b"x").is_err() {
            let final_path = ro.join("run.h5");
            let err = RunWriter::create(&final_path, &root(), &specs(), CHUNK).err().expect("must fail");
            assert!(err.to_string().contains(&final_path.display().to_string()), "{err}");
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn bad_requests_are_refused_with_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let final_path = dir.path().join("bad.h5");
    let mut dup = specs();
    dup.push(dup[0].clone());
    let mut reserved = specs();
    reserved[0].attributes.push(("units".into(), AttrValue::Str("kN".into())));
    let mut relative = specs();
    relative[0].path = "forces/wob".into();
    for bad in [dup, reserved, relative] {
        let err = RunWriter::create(&final_path, &root(), &bad, CHUNK).err().expect("fail");
        assert!(matches!(err, StoreError::Invalid { .. }), "{err:?}");
        assert!(err.to_string().contains("bad.h5.partial"), "{err}");
        assert!(!partial_path(&final_path).exists());
    }

    let mut w = RunWriter::create(&final_path, &root(), &specs(), CHUNK).unwrap();
    let err = w.push(&[1.0, 2.0]).unwrap_err();
    assert!(matches!(err, StoreError::RowLength { expected: 3, got: 2, .. }), "{err:?}");
    let err = w.write_array("/forces/wob", "N", &[1.0]).unwrap_err();
    assert!(err.to_string().contains("/forces/wob"), "{err}");
    let err = w.write_group_attributes("/s", &[("x".into(), AttrValue::Str("a\0b".into()))]).unwrap_err();
    assert!(matches!(err, StoreError::Invalid { .. }), "{err:?}");
    // Re-setting an attribute replaces it.
    w.write_group_attributes("/s", &[("x".into(), AttrValue::F64(1.0))]).unwrap();
    w.write_group_attributes("/s", &[("x".into(), AttrValue::I64(2))]).unwrap();
    let path = w.finish(RunStatus::Complete).unwrap();
    let r = RunReader::open(&path).unwrap();
    assert_eq!(r.attribute("/s", "x").unwrap(), AttrValue::I64(2));
}

#[test]
fn reader_errors_name_file_and_object() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_run(dir.path(), RunStatus::Complete, 10);
    let r = RunReader::open(&path).unwrap();
    let file = path.display().to_string();

    let err = r.series_f64("/forces/nope").unwrap_err();
    assert!(matches!(err, StoreError::MissingObject { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains(&file) && msg.contains("/forces/nope"), "{msg}");

    let err = r.attribute_f64("/forces/wob", "depth").unwrap_err();
    assert!(matches!(err, StoreError::MissingAttribute { .. }), "{err:?}");
    assert!(err.to_string().contains(&file), "{err}");

    let err = r.attribute_f64("/forces/wob", "units").unwrap_err();
    assert!(matches!(err, StoreError::WrongType { .. }), "{err:?}");
    let err = r.series_f64("/forces").unwrap_err();
    assert!(matches!(err, StoreError::WrongType { .. }), "{err:?}");
    assert!(r.root_attribute("nope").is_err());

    let missing = dir.path().join("missing.h5");
    let err = RunReader::open(&missing).err().expect("fail");
    assert!(err.to_string().contains(&missing.display().to_string()), "{err}");
    let junk = dir.path().join("junk.h5");
    std::fs::write(&junk, b"not hdf5").unwrap();
    let err = RunReader::open(&junk).err().expect("fail");
    assert!(err.to_string().contains(&junk.display().to_string()), "{err}");
}
