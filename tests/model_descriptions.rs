//! The checked-in modelDescription/ files are exactly what the code generates.

#[test]
fn checked_in_descriptions_match_the_code() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    if let Err(e) = codesign::export::check_descriptions(&dir) {
        panic!("{e}");
    }
}

#[test]
fn a_changed_description_is_detected_and_named() {
    let tmp = tempfile::tempdir().unwrap();
    codesign::export::write_descriptions(tmp.path()).unwrap();
    let p = tmp.path().join("fmi3/SuspensionController.xml");
    let text = std::fs::read_to_string(&p).unwrap().replace("max=\"8\"", "max=\"4\"");
    std::fs::write(&p, text).unwrap();
    let e = codesign::export::check_descriptions(tmp.path()).unwrap_err().to_string();
    assert!(e.contains("SuspensionController.xml differs"), "{e}");
    assert!(!e.contains("SuspensionPlant.xml"), "{e}");
}
