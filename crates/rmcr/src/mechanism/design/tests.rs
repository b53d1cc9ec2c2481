use super::*;

fn region() -> DesignRegion {
    scan(&DesignConfig::paper_6mm()).unwrap()
}

#[test]
fn every_feasible_point_satisfies_a_and_b_recomputed_from_the_spring() {
    let cfg = DesignConfig::paper_6mm();
    let r = region();
    assert!(r.feasible_count > 10, "{} feasible", r.feasible_count);
    for p in r.slices.iter().flat_map(|s| &s.points).filter(|p| p.feasible()) {
        let d = p.wire_diameter_mm * MM;
        let s = ExtensionSpring::new(d, p.outer_diameter_mm * MM, p.turns, cfg.material.shear_modulus_pa).unwrap();
        let k = s.stiffness_n_per_m();
        let x0 = cfg.preload / k;
        let preloaded = s.body_length_m() + 2.0 * s.mean_diameter_m() + x0;
        assert!(preloaded <= cfg.available_length, "(a) fails for {p:?}");
        let ext = x0 + cfg.lever_arm * cfg.rotation;
        assert!(ext <= s.max_extension_m(cfg.material.allowable_shear_pa(d)), "(b) fails for {p:?}");
        // At that extension the wire stress (eq. 3) is within the allowable stress.
        assert!(s.shear_stress_pa(k * ext) <= cfg.material.allowable_shear_pa(d) * (1.0 + 1e-12));
    }
}

#[test]
fn optimum_is_softest_feasible_and_on_the_boundary() {
    let r = region();
    let o = r.optimum.clone().expect("the default MRM has a feasible spring");
    let feasible: Vec<&DesignPoint> = r.slices.iter().flat_map(|s| &s.points).filter(|p| p.feasible()).collect();
    assert!(feasible.iter().all(|p| p.stiffness_mn_per_mm >= o.stiffness_mn_per_mm));
    // One more turn breaks a constraint: the optimum lies on the boundary of the region.
    let cfg = DesignConfig::paper_6mm();
    let next = evaluate(&cfg, o.wire_diameter_mm * MM, o.outer_diameter_mm * MM, o.turns + 1.0).unwrap();
    assert!(!next.feasible(), "{next:?}");
    assert!(o.turns + 1.0 <= cfg.turns.max, "optimum on the scan edge, not on a constraint");
    assert!(next.violated.contains(&Constraint::FitsInModule));
}

#[test]
fn infeasible_inputs_say_which_constraint_fails_and_by_how_much() {
    let cfg = DesignConfig { available_length: 1.0 * MM, ..DesignConfig::paper_6mm() };
    let r = scan(&cfg).unwrap();
    assert!(r.optimum.is_none() && r.feasible_count == 0);
    let c = r.closest.unwrap();
    assert!(c.violated.contains(&Constraint::FitsInModule) && c.margin_a_mm < 0.0, "{c:?}");
    // A single spring evaluated directly.
    let p = evaluate(&DesignConfig::paper_6mm(), 0.05 * MM, 0.5 * MM, 3.0).unwrap();
    assert!(p.violated.contains(&Constraint::WithinAllowableExtension) && p.margin_b_mm < 0.0, "{p:?}");
}

#[test]
fn config_file_overrides_and_located_errors() {
    let cfg = config_from_toml_str(
        "preload_mn = 10.0\nmaterial = \"stainless-302\"\nturns = { min = 5, max = 30 }\n",
        "d.toml",
    )
    .unwrap();
    assert_eq!(cfg.preload, 10e-3);
    assert_eq!(cfg.material.name, "stainless-302");
    assert_eq!(cfg.turns.steps, 26);
    let e = config_from_toml_str("preload_mn = 10.0\nlever_arm_mm = -1.0\n", "d.toml").unwrap_err().to_string();
    assert!(e.contains("d.toml:2") && e.contains("lever_arm_mm"), "{e}");
    let e = config_from_toml_str("\nleverarm_mm = 1.0\n", "d.toml").unwrap_err().to_string();
    assert!(e.contains("d.toml:2") && e.contains("leverarm_mm"), "{e}");
    let e = config_from_toml_str("material = \"brass\"\n", "d.toml").unwrap_err().to_string();
    assert!(e.contains("d.toml:1") && e.contains("brass") && e.contains("music-wire"), "{e}");
}
