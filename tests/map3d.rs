//! 3-D maps (`map --x --y --z`): every z slice is exactly the 2-D map of
//! the study at that z value, the combined `map.csv` carries all three
//! coordinates, `map3d.json` the periodic share per slice, and a z axis
//! that moves the same quantity as x or y is refused.
use std::process::Command;

fn gearchaos(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearchaos"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn slices_are_the_two_dimensional_maps_at_each_z() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m3 = d.join("m3");
    let xy = ["--x", "omega:0.2:1.6:12", "--y", "backlash:0.02:0.2:5"];
    let mut a = vec!["map", "studies/seed-map.toml"];
    a.extend(xy);
    a.extend([
        "--z",
        "damping:0.03:0.15:3",
        "--quiet",
        "--out",
        m3.to_str().unwrap(),
    ]);
    let (ok, err) = gearchaos(&a);
    assert!(ok, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m3.join("map3d.json")).unwrap()).unwrap();
    let slices = summary["slices"].as_array().unwrap();
    assert_eq!(slices.len(), 3);
    let combined = std::fs::read_to_string(m3.join("map.csv")).unwrap();
    let mut lines = combined.lines();
    assert!(lines.next().unwrap().starts_with("z,x,y,"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3 * 12 * 5);
    for (k, z) in [0.03, 0.09, 0.15].iter().enumerate() {
        // The same slice as a 2-D map of the study at that damping ratio.
        let two = d.join(format!("two-{k}"));
        let set = format!("mesh.damping_ratio={z}");
        let mut b = vec!["map", "studies/seed-map.toml"];
        b.extend(xy);
        b.extend(["--set", &set, "--quiet", "--out", two.to_str().unwrap()]);
        let (ok, err) = gearchaos(&b);
        assert!(ok, "{err}");
        let slice = m3.join(format!("z-{k:02}"));
        for f in [
            "map.csv",
            "map_class.svg",
            "map_lle.svg",
            "map_dynamic_factor.svg",
        ] {
            assert!(
                std::fs::read(slice.join(f)).unwrap() == std::fs::read(two.join(f)).unwrap(),
                "slice {k}: {f} differs from the 2-D map at z = {z}"
            );
        }
        // The combined table: z, then the slice's rows.
        let own = std::fs::read_to_string(slice.join("map.csv")).unwrap();
        for (i, line) in own.lines().skip(1).enumerate() {
            let r = rows[k * 60 + i];
            let (zv, rest) = r.split_once(',').unwrap();
            assert!((zv.parse::<f64>().unwrap() - z).abs() < 1e-12);
            assert_eq!(rest, line);
        }
        // The periodic share from the slice's own classes.
        let classes: Vec<&str> = own
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(6).unwrap())
            .collect();
        let periodic = classes.iter().filter(|c| c.starts_with("period-")).count();
        let share = slices[k]["periodic_fraction"].as_f64().unwrap();
        assert!((share - periodic as f64 / 60.0).abs() < 1e-12, "{share}");
    }
    // One figure grid per quantity, a panel per slice titled with its z.
    for f in ["map3d_class", "map3d_lle", "map3d_dynamic_factor"] {
        let svg = std::fs::read_to_string(m3.join(format!("{f}.svg"))).unwrap();
        for z in ["0.03", "0.09", "0.15"] {
            assert!(svg.contains(&format!("= {z}\n")), "{f}: no panel for {z}");
        }
        assert!(m3.join(format!("{f}.png")).is_file());
    }
    // The z axis must move a third quantity.
    let bad = d.join("bad");
    let mut c = vec!["map", "studies/seed-map.toml"];
    c.extend(xy);
    c.extend(["--z", "rpm:1000:2000:2", "--out", bad.to_str().unwrap()]);
    let (ok, err) = gearchaos(&c);
    assert!(
        !ok && (err.contains("map.z_param") || err.contains("--z")),
        "{err}"
    );
    assert!(err.contains("same quantity"), "{err}");
}
