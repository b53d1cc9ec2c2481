//! The paper's sequences (Fig. 9; §IV-C/D), as scenario text. The shipped
//! `examples/scenarios/*.toml` are tested to be identical to these.

/// Built-in scenario names.
pub(super) const NAMES: &[&str] = &[
    "paper-sequence",
    "paper-mcr-sequence",
    "paper-sequence-mrm2-cw",
    "paper-sequence-heated",
    "mrm1-heat-cool",
    "paper-hcs-sequence",
];

pub(super) fn text(name: &str) -> Option<&'static str> {
    match name {
        "paper-sequence" => Some(PAPER_SEQUENCE),
        "paper-mcr-sequence" => Some(PAPER_MCR_SEQUENCE),
        "paper-sequence-mrm2-cw" => Some(PAPER_SEQUENCE_MRM2_CW),
        "paper-sequence-heated" => Some(PAPER_SEQUENCE_HEATED),
        "mrm1-heat-cool" => Some(MRM1_HEAT_COOL),
        "paper-hcs-sequence" => Some(PAPER_HCS_SEQUENCE),
        _ => None,
    }
}

const PAPER_SEQUENCE: &str = r#"# The paper's motion sequence (Fig. 9) on the RMCR, in rmcr's conventions:
# psi is body-frame (paper angle = 90 deg + psi), the field starts at 4 mT along +y.
name = "paper-sequence"
robot = "paper-rmcr"
model = "rod"
resolution_deg = 1.0

[field]
magnitude_mt = 4.0
angle_deg = 90.0

# Step-1: MRM-1 from 90 to -135 deg (paper): psi 0 -> -225, clockwise; the robot curls.
[[steps]]
name = "Step-1"
reprogram = { module = "MRM-1", to_deg = -225.0 }

# Step-2: MRM-2 from 90 to 135 deg (paper): psi 0 -> +45; the modules approach.
[[steps]]
name = "Step-2"
reprogram = { module = "MRM-2", to_deg = 45.0 }

# Step-3: the field turns 90 deg clockwise, 180 deg counter-clockwise, 90 deg clockwise.
[[steps]]
name = "Step-3a"
field = { to_deg = 0.0 }

[[steps]]
name = "Step-3b"
field = { to_deg = 180.0 }

[[steps]]
name = "Step-3c"
field = { to_deg = 90.0 }

# Step-4: MRM-1 back counter-clockwise, psi -225 -> 0; the modules separate.
[[steps]]
name = "Step-4"
reprogram = { module = "MRM-1", to_deg = 0.0 }

# Step-5: MRM-2 back clockwise, psi +45 -> 0; the robot straightens.
[[steps]]
name = "Step-5"
reprogram = { module = "MRM-2", to_deg = 0.0 }
"#;

const PAPER_MCR_SEQUENCE: &str = r#"# The paper's sequence on the regular MCR (Figs. 10-11): the same robot with both magnets
# fixed at psi = 0. Steps 1, 2, 4 and 5 reprogram magnets, which an MCR cannot do, so they
# are left out; only the field steps of Step-3 act.
name = "paper-mcr-sequence"
robot = "paper-mcr"
model = "rod"
resolution_deg = 1.0

[field]
magnitude_mt = 4.0
angle_deg = 90.0

[[steps]]
name = "Step-3a"
field = { to_deg = 0.0 }

[[steps]]
name = "Step-3b"
field = { to_deg = 180.0 }

[[steps]]
name = "Step-3c"
field = { to_deg = 90.0 }
"#;

const PAPER_SEQUENCE_HEATED: &str = r#"# The paper's motion sequence (Fig. 9) with MRM-1 turned by heating its SMA spring instead of
# by a prescribed angle: 130 mA for 8 s in Step-1 (the current then stays off, the module is
# held by friction while the next steps take no time), cooling for 10 s in Step-4. MRM-2 is
# still reprogrammed by angle. psi(t) of MRM-1 follows from the MRM mechanism coupled to the
# robot's shape (docs/mechanism.md, docs/scenarios.md).
name = "paper-sequence-heated"
robot = "paper-rmcr"
model = "pcc"
resolution_deg = 1.0

[field]
magnitude_mt = 4.0
angle_deg = 90.0

# Step-1: heat MRM-1; it turns clockwise (psi decreasing) and the robot curls.
[[steps]]
name = "Step-1"
heat = { module = "MRM-1", current_ma = 130.0, duration_s = 8.0 }

# Step-2: MRM-2 from 90 to 135 deg (paper): psi 0 -> +45.
[[steps]]
name = "Step-2"
reprogram = { module = "MRM-2", to_deg = 45.0 }

# Step-3: the field turns 90 deg clockwise, 180 deg counter-clockwise, 90 deg clockwise.
[[steps]]
name = "Step-3a"
field = { to_deg = 0.0 }

[[steps]]
name = "Step-3b"
field = { to_deg = 180.0 }

[[steps]]
name = "Step-3c"
field = { to_deg = 90.0 }

# Step-4: MRM-1 cools (current 0 for 10 s); the SWS turns it back.
[[steps]]
name = "Step-4"
heat = { module = "MRM-1", current_ma = 0.0, duration_s = 10.0 }

# Step-5: MRM-2 back, psi +45 -> 0.
[[steps]]
name = "Step-5"
reprogram = { module = "MRM-2", to_deg = 0.0 }
"#;

const MRM1_HEAT_COOL: &str = r#"# One reprogramming of MRM-1 on the robot, as in the paper's Step-1 (4 mT along +y): 130 mA
# for 8 s, then 8 s with the current off. The summary's reprogramming_time_s is the rise time
# (current on -> 90 % of the turn) plus the return time (current off -> back within 10 %);
# the paper measured about 10 s for heating plus cooling (Fig. 7).
name = "mrm1-heat-cool"
robot = "paper-rmcr"
model = "pcc"
resolution_deg = 1.0

[field]
magnitude_mt = 4.0
angle_deg = 90.0

[[steps]]
name = "Step-1"
heat = { module = "MRM-1", current_ma = 130.0, duration_s = 8.0, cool_s = 8.0 }
"#;

const PAPER_SEQUENCE_MRM2_CW: &str = r#"# The paper's motion sequence (Fig. 9) with Step-2 turned the other way (MRM-2 psi 0 -> -45),
# rmcr's reading of Fig. 9 under which the modules stick in Steps 2-3 and part in Step-4.
# Otherwise as paper-sequence, in rmcr's conventions:
# psi is body-frame (paper angle = 90 deg + psi), the field starts at 4 mT along +y.
name = "paper-sequence-mrm2-cw"
robot = "paper-rmcr"
model = "rod"
resolution_deg = 1.0

[field]
magnitude_mt = 4.0
angle_deg = 90.0

# Step-1: MRM-1 from 90 to -135 deg (paper): psi 0 -> -225, clockwise; the robot curls.
[[steps]]
name = "Step-1"
reprogram = { module = "MRM-1", to_deg = -225.0 }

# Step-2, mirrored: MRM-2 psi 0 -> -45 (clockwise), the sense that brings MRM-2 toward
# MRM-1 after the counter-clockwise curl of Step-1 (see docs/scenarios.md).
[[steps]]
name = "Step-2"
reprogram = { module = "MRM-2", to_deg = -45.0 }

# Step-3: the field turns 90 deg clockwise, 180 deg counter-clockwise, 90 deg clockwise.
[[steps]]
name = "Step-3a"
field = { to_deg = 0.0 }

[[steps]]
name = "Step-3b"
field = { to_deg = 180.0 }

[[steps]]
name = "Step-3c"
field = { to_deg = 90.0 }

# Step-4: MRM-1 back counter-clockwise, psi -225 -> 0; the modules separate.
[[steps]]
name = "Step-4"
reprogram = { module = "MRM-1", to_deg = 0.0 }

# Step-5: MRM-2 back counter-clockwise, psi -45 -> 0; the robot straightens.
[[steps]]
name = "Step-5"
reprogram = { module = "MRM-2", to_deg = 0.0 }
"#;

const PAPER_HCS_SEQUENCE: &str = r#"# The paper's motion sequence (Fig. 9) driven by the built-in coil system paper-hcs
# instead of an ideal uniform field: the coils' currents are solved for the 4 mT centre
# field, and Step-3 turns that field by setting the currents (ramped 1 deg at a time).
# The workspace centre sits at the middle of the 78 mm robot (base at the origin).
name = "paper-hcs-sequence"
robot = "paper-rmcr"
model = "rod"
resolution_deg = 1.0
sources = "paper-hcs"
sources_offset_mm = [0.0, 39.0, 0.0]

[coils]
field_mt = 4.0
angle_deg = 90.0

# Step-1: MRM-1 from 90 to -135 deg (paper): psi 0 -> -225, clockwise; the robot curls.
[[steps]]
name = "Step-1"
reprogram = { module = "MRM-1", to_deg = -225.0 }

# Step-2: MRM-2 from 90 to 135 deg (paper): psi 0 -> +45; the modules approach.
[[steps]]
name = "Step-2"
reprogram = { module = "MRM-2", to_deg = 45.0 }

# Step-3: the coils turn the field 90 deg clockwise, 180 deg counter-clockwise, 90 deg
# clockwise.
[[steps]]
name = "Step-3a"
coils = { to_deg = 0.0 }

[[steps]]
name = "Step-3b"
coils = { to_deg = 180.0 }

[[steps]]
name = "Step-3c"
coils = { to_deg = 90.0 }

# Step-4: MRM-1 back counter-clockwise, psi -225 -> 0; the modules separate.
[[steps]]
name = "Step-4"
reprogram = { module = "MRM-1", to_deg = 0.0 }

# Step-5: MRM-2 back clockwise, psi +45 -> 0; the robot straightens.
[[steps]]
name = "Step-5"
reprogram = { module = "MRM-2", to_deg = 0.0 }
"#;
