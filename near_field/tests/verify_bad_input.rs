//! Verification, issue item 10: bad input gives an error that names the
//! offending key (config) or file (mesh) and says what is valid.
//! Reference: the contract of `config.rs` (`ConfigError` carries the dotted
//! key; unknown keys are rejected by `deny_unknown_fields`) and of
//! `mesh::read_gmsh` (MSH 4.1 only, errors name the file).

mod common;

use common::*;
use near_field::config::{NearFieldConfig, SensorConfig};
use near_field::mesh::{read_gmsh, MeshError, SectorMeshSpec};

fn expect_key(cfg: &NearFieldConfig, key: &str) -> String {
    let e = cfg.validate().expect_err("config should be rejected");
    let msg = e.to_string();
    assert_eq!(e.key, key, "wrong key in {msg:?}");
    assert!(msg.contains(key), "message does not name `{key}`: {msg}");
    println!("{key}: {msg}");
    msg
}

#[test]
fn base_config_is_valid() {
    base_config().validate().expect("quick.toml is valid");
}

#[test]
fn local_stepping_with_the_continuum_target_is_refused_with_the_reason() {
    let mut c = base_config();
    c.target.mode = near_field::config::TargetMode::Continuum;
    c.time.stepping = near_field::config::Stepping::Local;
    let msg = expect_key(&c, "time.stepping");
    assert!(msg.contains("global"), "no way out offered: {msg}");
    c.time.stepping = near_field::config::Stepping::Global;
    c.validate()
        .expect("continuum with the global step is valid");
    let mut c = base_config();
    c.time.max_level = 16;
    expect_key(&c, "time.max_level");
}

#[test]
fn negative_modulus_names_the_key() {
    let mut c = base_config();
    c.target.k_el = -10.0e6;
    expect_key(&c, "target.k_el");
    let mut c = base_config();
    c.target.shear_modulus = -1.0;
    expect_key(&c, "target.shear_modulus");
    let mut c = base_config();
    c.impactor.young = -64e9;
    expect_key(&c, "impactor.young");
}

#[test]
fn sensor_outside_the_domain_names_the_sensor() {
    let outside = [
        [0.0, 0.0, 0.05],   // above the free surface
        [0.0, 0.0, -1.5],   // below the bottom (depth 0.9 m)
        [2.0, 0.1, -0.1],   // beyond the wall (radius 0.9 m)
        [0.1, -0.05, -0.1], // azimuth below 0
        [0.05, 0.1, -0.1],  // azimuth 63 deg > 30 deg
    ];
    for p in outside {
        let e = with_sensor(p)
            .validate()
            .expect_err("sensor outside accepted");
        println!("{p:?}: {e}");
        assert_eq!(
            e.key,
            format!("sensor[{}].position", base_config().sensors.len()),
            "{e}"
        );
        assert!(e.to_string().contains("outside the target"), "{e}");
    }
}

fn with_sensor(p: [f64; 3]) -> NearFieldConfig {
    let mut c = base_config();
    c.sensors.push(SensorConfig {
        name: "BAD".into(),
        position: p,
    });
    c
}

/// A sensor position that is not a number must be rejected too (every
/// comparison with NaN is false, so a range check alone lets it through).
#[test]
fn non_finite_sensor_position_is_rejected() {
    for p in [
        [f64::NAN, 0.0, -0.1],
        [0.0, 0.0, f64::NAN],
        [f64::INFINITY, 0.0, -0.1],
    ] {
        let r = with_sensor(p).validate();
        println!("{p:?}: {r:?}");
        let e = r.expect_err("non-finite sensor position accepted");
        assert!(e.key.starts_with("sensor["), "{e}");
    }
}

#[test]
fn h_max_below_h_min_names_the_key() {
    let mut c = base_config();
    c.mesh.h_min = 0.05;
    c.mesh.h_max = 0.01;
    let msg = expect_key(&c, "mesh.h_max");
    assert!(msg.contains("h_min"), "{msg}");
}

#[test]
fn outer_zone_keys_are_checked() {
    // h_far below h_max with an outer zone.
    let mut c = base_config();
    c.mesh.fine_radius = 0.2;
    c.mesh.h_far = 0.5 * c.mesh.h_max;
    let msg = expect_key(&c, "mesh.h_far");
    assert!(msg.contains("h_max"), "{msg}");
    // h_far without an outer zone does nothing: refused, saying why.
    let mut c = base_config();
    c.mesh.h_far = 0.1;
    let msg = expect_key(&c, "mesh.h_far");
    assert!(msg.contains("fine_radius"), "{msg}");
    // A negative outer radius.
    let mut c = base_config();
    c.mesh.fine_radius = -0.1;
    expect_key(&c, "mesh.fine_radius");
    // A valid outer zone passes.
    let mut c = base_config();
    c.mesh.fine_radius = 0.2;
    c.mesh.h_far = c.mesh.h_max * 1.5;
    c.validate().expect("valid outer zone");
}

#[test]
fn eps_fc_out_of_range_names_the_key() {
    for v in [0.0, 1.0, 1.5, -0.2] {
        let mut c = base_config();
        c.target.eps_fc = v;
        expect_key(&c, "target.eps_fc");
    }
}

#[test]
fn unknown_key_is_a_parse_error_naming_it() {
    let text = std::fs::read_to_string(QUICK_TOML).unwrap();
    // A typo in [target]: k_el -> k_ell.
    let typo = text.replacen("k_el = ", "k_ell = ", 1);
    assert_ne!(typo, text);
    let e = toml::from_str::<NearFieldConfig>(&typo).expect_err("typo accepted");
    let msg = e.to_string();
    println!("unknown key: {msg}");
    assert!(msg.contains("k_ell"), "{msg}");
    // An extra key in a section.
    let extra = text.replacen("[contact]", "[contact]\npenalty = 3.0", 1);
    let msg = toml::from_str::<NearFieldConfig>(&extra)
        .expect_err("extra key accepted")
        .to_string();
    assert!(msg.contains("penalty"), "{msg}");
}

fn spec() -> SectorMeshSpec {
    SectorMeshSpec {
        radius: 0.15,
        depth: 0.1,
        angle_deg: 30.0,
        h_min: 0.004,
        h_max: 0.02,
        growth: 0.3,
        fine_radius: 0.0,
        h_far: 0.0,
    }
}

#[test]
fn msh22_file_is_rejected_with_a_hint() {
    let dir = temp_dir("msh22");
    let path = dir.join("old.msh");
    std::fs::write(
        &path,
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 0.01 0 0\n3 0 0.01 0\n4 0 0 -0.01\n$EndNodes\n$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n",
    )
    .unwrap();
    let e = read_gmsh(&path, &spec()).expect_err("MSH 2.2 accepted");
    let msg = e.to_string();
    println!("MSH 2.2: {msg}");
    assert!(matches!(e, MeshError::Format { .. }), "{e:?}");
    assert!(
        msg.contains("old.msh"),
        "message does not name the file: {msg}"
    );
    assert!(msg.contains("2.2") && msg.contains("4.1"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_mesh_file_names_the_path() {
    let path = std::path::Path::new("/nonexistent/cosim-verify/target.msh");
    let e = read_gmsh(path, &spec()).expect_err("missing file accepted");
    let msg = e.to_string();
    println!("missing: {msg}");
    assert!(matches!(e, MeshError::Io { .. }), "{e:?}");
    assert!(
        msg.contains("/nonexistent/cosim-verify/target.msh"),
        "{msg}"
    );
}

#[test]
fn depth_stiffness_and_attenuation_keys_are_checked() {
    let cases: [(fn(&mut NearFieldConfig), &str); 9] = [
        (
            |c| c.target.depth_stiffness_exponent = -0.1,
            "target.depth_stiffness_exponent",
        ),
        (
            |c| c.target.depth_stiffness_exponent = 2.5,
            "target.depth_stiffness_exponent",
        ),
        (
            |c| c.target.depth_stiffness_exponent = f64::NAN,
            "target.depth_stiffness_exponent",
        ),
        (
            |c| c.target.depth_stiffness_reference = 0.0,
            "target.depth_stiffness_reference",
        ),
        (|c| c.target.inverse_q = 0.6, "target.inverse_q"),
        (|c| c.target.inverse_q = -0.01, "target.inverse_q"),
        (
            |c| c.target.attenuation_band = [3.0e4, 300.0],
            "target.attenuation_band",
        ),
        (
            |c| c.target.attenuation_band = [0.0, 300.0],
            "target.attenuation_band",
        ),
        (
            |c| c.target.attenuation_mechanisms = 6,
            "target.attenuation_mechanisms",
        ),
    ];
    for (edit, key) in cases {
        let mut c = base_config();
        edit(&mut c);
        expect_key(&c, key);
    }
    let mut c = base_config();
    c.target.depth_stiffness_exponent = 1.0 / 3.0;
    c.target.inverse_q = 0.05;
    c.validate().expect("valid values accepted");
    // A misspelt key is an error naming it.
    let text = std::fs::read_to_string(QUICK_TOML).unwrap().replacen(
        "[target]\n",
        "[target]\ninverse_Q = 0.05\n",
        1,
    );
    let e = toml::from_str::<NearFieldConfig>(&text).expect_err("unknown key");
    println!("{e}");
    assert!(e.to_string().contains("inverse_Q"), "{e}");
}

#[test]
fn bead_contact_keys_are_checked() {
    // target.erosion_stretch: 0 (off) or a stretch above 1.
    for bad in [0.5, 1.0, -2.0, f64::INFINITY, f64::NAN] {
        let mut c = base_config();
        c.target.erosion_stretch = bad;
        let msg = expect_key(&c, "target.erosion_stretch");
        assert!(msg.contains("> 1"), "no valid range given: {msg}");
    }
    let mut c = base_config();
    c.target.erosion_stretch = 2.0;
    c.validate().expect("stretch 2 accepted");
    // The enumerated keys name the key and the valid values when misspelt.
    for (section, line, key) in [
        ("[contact]\n", "normal_law = \"incremental\"\n", None),
        (
            "[contact]\n",
            "normal_law = \"hypoelastic\"\n",
            Some("hypoelastic"),
        ),
        ("[target]\n", "eroded_nodes = \"contact\"\n", None),
        ("[target]\n", "eroded_nodes = \"kept\"\n", Some("kept")),
    ] {
        let text = std::fs::read_to_string(QUICK_TOML).unwrap().replacen(
            section,
            &format!("{section}{line}"),
            1,
        );
        let parsed = toml::from_str::<NearFieldConfig>(&text);
        match key {
            None => {
                parsed.unwrap_or_else(|e| panic!("{line}: {e}"));
            }
            Some(word) => {
                let e = parsed.expect_err("bad value accepted").to_string();
                println!("{e}");
                assert!(e.contains(word), "{e}");
            }
        }
    }
}

/// `time.safety` above the contact heap's limit `1 / sqrt(1 + t_r)` is
/// refused, naming the stick ratio that sets it (the limit is measured in
/// `verify_stable_step.rs`).
#[test]
fn safety_beyond_the_heaps_stable_limit_names_the_stick_ratio() {
    let mut c = base_config();
    c.contact.tangential_ratio = 1.0;
    c.time.safety = 0.75;
    let msg = expect_key(&c, "time.safety");
    assert!(
        msg.contains("contact.tangential_ratio") && msg.contains("0.707"),
        "{msg}"
    );
    c.time.safety = 0.7;
    c.validate().expect("0.7 is below 0.707");
    c.contact.tangential_ratio = 0.0;
    c.time.safety = 0.95;
    c.validate().expect("without stick the limit is 1");
    c.time.safety = 1.0;
    expect_key(&c, "time.safety");
}
