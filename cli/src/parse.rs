//! Parsers for the CLI's compound arguments.

use isovol::{DVec3, Error, Result};

/// `x,y,z`.
pub fn vec3(text: &str, flag: &str) -> Result<DVec3> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(Error::InvalidArgument {
            name: flag.into(),
            message: format!("`{text}` should be three comma-separated numbers x,y,z"),
        });
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| Error::InvalidArgument {
                name: flag.into(),
                message: format!("`{p}` in `{text}` is not a finite number"),
            })?;
    }
    Ok(DVec3::from_array(v))
}

/// `N` or `NU,NV,NW`.
pub fn triple(text: &str, flag: &str) -> Result<[usize; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let parse = |p: &str| {
        p.parse::<usize>().map_err(|_| Error::InvalidArgument {
            name: flag.into(),
            message: format!("`{p}` is not a non-negative integer"),
        })
    };
    match parts.as_slice() {
        [n] => Ok([parse(n)?; 3]),
        [a, b, c] => Ok([parse(a)?, parse(b)?, parse(c)?]),
        _ => Err(Error::InvalidArgument {
            name: flag.into(),
            message: format!("`{text}` should be N or NU,NV,NW"),
        }),
    }
}

/// `x,y,z->x,y,z`.
pub fn drag(text: &str) -> Result<(DVec3, DVec3)> {
    let (a, b) = text
        .split_once("->")
        .ok_or_else(|| Error::InvalidArgument {
            name: "--drag".into(),
            message: format!("`{text}` should look like x,y,z->x,y,z"),
        })?;
    Ok((vec3(a, "--drag")?, vec3(b, "--drag")?))
}

/// `falloff:RADIUS` or `falloff:RADIUS@x,y,z`.
pub fn falloff(text: &str) -> Result<(f64, Option<DVec3>)> {
    let bad = |m: String| Error::InvalidArgument {
        name: "--weights".into(),
        message: m,
    };
    let rest = text.strip_prefix("falloff:").ok_or_else(|| {
        bad(format!(
            "`{text}`: the supported form is falloff:RADIUS[@x,y,z]"
        ))
    })?;
    let (r, center) = match rest.split_once('@') {
        Some((r, c)) => (r, Some(vec3(c, "--weights")?)),
        None => (rest, None),
    };
    let radius = r
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| bad(format!("radius `{r}` must be a positive number")))?;
    Ok((radius, center))
}

/// `AXIS:LO..HI` (or `AXIS:I`) lattice node layers.
pub fn fix_range(text: &str) -> Result<(isovol::Axis, usize, usize)> {
    let bad = |m: String| Error::InvalidArgument {
        name: "--fix".into(),
        message: m,
    };
    let (axis, range) = text
        .split_once(':')
        .ok_or_else(|| bad(format!("`{text}` should look like z:0..1")))?;
    let axis = match axis.trim() {
        a if a.len() == 1 => a.chars().next().and_then(isovol::Axis::from_char),
        _ => None,
    }
    .ok_or_else(|| bad(format!("`{axis}` is not x, y or z")))?;
    let index = |p: &str| {
        p.trim()
            .parse::<usize>()
            .map_err(|_| bad(format!("`{p}` is not a node index")))
    };
    let (lo, hi) = match range.split_once("..") {
        Some((a, b)) => (index(a)?, index(b)?),
        None => (index(range)?, index(range)?),
    };
    if lo > hi {
        return Err(bad(format!("empty range {lo}..{hi}")));
    }
    Ok((axis, lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        assert_eq!(
            drag("0,0,1 -> 0.5,0,1").unwrap().1,
            DVec3::new(0.5, 0.0, 1.0)
        );
        assert!(drag("0,0,1").is_err());
        assert!(vec3("1,2", "--x").is_err());
        assert!(vec3("1,nan,2", "--x").is_err());
        assert_eq!(triple("4", "--dims").unwrap(), [4, 4, 4]);
        assert_eq!(triple("4,5,6", "--dims").unwrap(), [4, 5, 6]);
        assert!(triple("4,5", "--dims").is_err());
        assert_eq!(falloff("falloff:0.5").unwrap(), (0.5, None));
        assert!(falloff("falloff:-1").is_err());
        assert!(falloff("gauss:1").is_err());
        assert_eq!(fix_range("z:0..1").unwrap(), (isovol::Axis::W, 0, 1));
        assert_eq!(fix_range("x:3").unwrap(), (isovol::Axis::U, 3, 3));
        assert!(
            fix_range("q:1").is_err() && fix_range("z:2..1").is_err() && fix_range("z").is_err()
        );
    }
}
