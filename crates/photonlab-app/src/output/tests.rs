use super::*;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn outputs_appear_together_and_only_on_commit() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a.png");
    let b = d.path().join("b.csv");
    let mut o = Outputs::new();
    let fa = o.file("out", &a, Kind::Image).unwrap();
    let fb = o.file("csv", &b, Kind::Text).unwrap();
    o.write(fa, b"1").unwrap();
    o.write(fb, b"2").unwrap();
    assert!(!a.exists() && !b.exists());
    o.commit().unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), b"1");
    assert_eq!(std::fs::read(&b).unwrap(), b"2");
    assert_eq!(names(d.path()), ["a.png", "b.csv"]);
}

#[test]
fn a_dropped_plan_leaves_nothing() {
    let d = tempfile::tempdir().unwrap();
    {
        let mut o = Outputs::new();
        let f = o.file("out", &d.path().join("a.png"), Kind::Image).unwrap();
        o.write(f, b"1").unwrap();
        o.dir("dir", &d.path().join("sim")).unwrap();
    }
    assert!(names(d.path()).is_empty());
    // The registry the signal handler cleans is process-wide and other tests run in
    // parallel: none of this plan's temporaries may be left in it.
    let root = d.path().canonicalize().unwrap();
    assert!(!pending()
        .staged
        .iter()
        .any(|p| p.starts_with(&root) || p.starts_with(d.path())));
}

#[test]
fn outputs_never_resolve_to_inputs_or_each_other() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in.png");
    std::fs::write(&input, b"x").unwrap();
    let link = d.path().join("link.png");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&input, &link).unwrap();
    let hard = d.path().join("hard.png");
    std::fs::hard_link(&input, &hard).unwrap();
    let mut o = Outputs::new();
    o.input("input", &input);
    for p in [&input, &link, &hard] {
        let e = o.file("out", p, Kind::Image).unwrap_err();
        assert!(e.to_string().contains("never overwrites an input"), "{e}");
        assert!(e.is_input_error());
    }
    let dotted = d.path().join(".").join("in.png");
    assert!(o.file("out", &dotted, Kind::Image).is_err());
    o.file("out", &d.path().join("x.png"), Kind::Image).unwrap();
    let e = o
        .file("display", &d.path().join("x.png"), Kind::Image)
        .unwrap_err();
    assert!(e.to_string().contains("same path as `out`"), "{e}");
    let e = o.dir("out", d.path()).unwrap_err();
    assert!(e.to_string().contains("contains the input"), "{e}");
    assert_eq!(std::fs::read(&input).unwrap(), b"x");
}

#[cfg(unix)]
#[test]
fn a_dangling_link_to_another_output_is_the_same_path() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("x.png");
    let link = d.path().join("display.png");
    std::os::unix::fs::symlink("x.png", &link).unwrap();
    let mut o = Outputs::new();
    o.file("out", &out, Kind::Image).unwrap();
    let e = o.file("display", &link, Kind::Image).unwrap_err();
    assert!(e.to_string().contains("same path as `out`"), "{e}");
    // Alone, a dangling link's output is written where the link points.
    drop(o);
    let mut o = Outputs::new();
    let f = o.file("out", &link, Kind::Image).unwrap();
    o.write(f, b"via link").unwrap();
    o.commit().unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"via link");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[cfg(unix)]
#[test]
fn devices_pipes_and_links_to_them_are_never_outputs() {
    let d = tempfile::tempdir().unwrap();
    let link = d.path().join("null.tiff");
    std::os::unix::fs::symlink("/dev/null", &link).unwrap();
    let fifo = d.path().join("fifo.tiff");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let mut o = Outputs::new();
    for p in [Path::new("/dev/null"), link.as_path()] {
        let e = o.file("out", p, Kind::Text).unwrap_err();
        assert!(e.to_string().contains("is a device"), "{e}");
        assert!(e.is_input_error());
    }
    if made.is_ok_and(|s| s.success()) {
        let e = o.file("out", &fifo, Kind::Image).unwrap_err();
        assert!(e.to_string().contains("named pipe"), "{e}");
    }
}

#[test]
fn bad_paths_are_refused_before_anything_is_written() {
    let d = tempfile::tempdir().unwrap();
    let mut o = Outputs::new();
    let e = o
        .file("plot", &d.path().join("p.xyz"), Kind::Plot)
        .unwrap_err();
    assert!(e.to_string().contains("use .png or .svg"), "{e}");
    let e = o
        .file("out", Path::new("/nonexistent/x.png"), Kind::Image)
        .unwrap_err();
    assert!(e.to_string().contains("does not exist"), "{e}");
    assert!(e.is_input_error());
    let e = o.file("out", d.path(), Kind::Text).unwrap_err();
    assert!(e.to_string().contains("is a directory"), "{e}");
    assert!(names(d.path()).is_empty());
}

#[test]
fn a_failed_commit_restores_every_previous_file() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a.txt");
    std::fs::write(&a, b"old").unwrap();
    let b = d.path().join("b.txt");
    let mut o = Outputs::new();
    let fa = o.file("a", &a, Kind::Text).unwrap();
    let fb = o.file("b", &b, Kind::Text).unwrap();
    o.write(fa, b"new").unwrap();
    o.write(fb, b"new").unwrap();
    // Make the second rename fail: its staging file disappears.
    std::fs::remove_file(o.staging(fb)).unwrap();
    assert!(o.commit().is_err());
    assert_eq!(std::fs::read(&a).unwrap(), b"old");
    assert!(!b.exists());
    assert_eq!(names(d.path()), ["a.txt"]);
}

#[test]
fn output_directories_replace_only_photonlab_outputs() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sim");
    let mut o = Outputs::new();
    let od = o.dir("out", &out).unwrap();
    std::fs::write(o.dir_path(od).join("r.json"), b"{}").unwrap();
    o.commit().unwrap();
    assert!(out.join(OUTPUT_MARKER).is_file());
    let mut o = Outputs::new();
    let od = o.dir("out", &out).unwrap();
    std::fs::write(o.dir_path(od).join("s.json"), b"{}").unwrap();
    o.commit().unwrap();
    assert!(!out.join("r.json").exists() && out.join("s.json").exists());
    let foreign = d.path().join("home");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), b"keep").unwrap();
    let e = Outputs::new().dir("out", &foreign).unwrap_err();
    assert!(e.to_string().contains("not a photonlab output"), "{e}");
}

#[test]
fn a_batch_folder_takes_only_new_empty_or_photonlab_folders() {
    let d = tempfile::tempdir().unwrap();
    let user = d.path().join("user");
    std::fs::create_dir(&user).unwrap();
    std::fs::write(user.join("camera.png"), b"precious").unwrap();
    let e = OutputFolder::plan("out", &user).unwrap_err();
    assert!(e.to_string().contains("not a photonlab output"), "{e}");
    let file = d.path().join("f.png");
    std::fs::write(&file, b"x").unwrap();
    assert!(OutputFolder::plan("out", &file).is_err());
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let mut f = OutputFolder::plan("out", &empty).unwrap();
    f.create().unwrap();
    std::fs::write(empty.join("a.png"), b"1").unwrap();
    assert_eq!(f.finished(), 1);
    drop(f);
    // Marked now: the next batch may write into it, a folder it did not create stays.
    assert!(empty.join(OUTPUT_MARKER).is_file());
    let mut again = OutputFolder::plan("out", &empty).unwrap();
    again.create().unwrap();
    drop(again);
    assert!(empty.join("a.png").is_file());
    assert_eq!(std::fs::read(user.join("camera.png")).unwrap(), b"precious");
}
