//! The WGSL kernels, one file per kernel under `shaders/`, each prefixed with the shared
//! declarations (`common.wgsl`, and `state.wgsl` where the kernel reads the frame state).

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const STATE: &str = include_str!("../../shaders/state.wgsl");

/// `(name, body, needs the State struct)`, in pipeline order.
pub const KERNELS: [(&str, &str, bool); 8] = [
    ("ffd", include_str!("../../shaders/ffd.wgsl"), false),
    (
        "gradient",
        include_str!("../../shaders/gradient.wgsl"),
        false,
    ),
    (
        "alpha_partial",
        include_str!("../../shaders/alpha_partial.wgsl"),
        false,
    ),
    (
        "alpha_reduce",
        include_str!("../../shaders/alpha_reduce.wgsl"),
        false,
    ),
    ("solve", include_str!("../../shaders/solve.wgsl"), true),
    ("offsets", include_str!("../../shaders/offsets.wgsl"), true),
    ("update", include_str!("../../shaders/update.wgsl"), false),
    ("normals", include_str!("../../shaders/normals.wgsl"), false),
];

/// The full source of a kernel: the shared prelude, then its own file.
pub fn source(name: &str) -> Option<String> {
    let (_, body, state) = KERNELS.iter().find(|(n, _, _)| *n == name)?;
    let mut s = String::from(COMMON);
    if *state {
        s.push_str(STATE);
    }
    s.push_str(body);
    Some(s)
}
