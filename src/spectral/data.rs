//! The CIE tables embedded in the binary (see `data/SOURCES.md`) and their CSV parser.
//!
//! Format: `#` comment lines, one header row, then `wavelength_nm,value[,value...]` rows.

pub(crate) const CMF_1931_2DEG: &str = include_str!("data/cie1931_2deg_cmf.csv");
pub(crate) const D65: &str = include_str!("data/cie_d65.csv");
pub(crate) const A: &str = include_str!("data/cie_illuminant_a.csv");
pub(crate) const F: [&str; 12] = [
    include_str!("data/cie_f1.csv"),
    include_str!("data/cie_f2.csv"),
    include_str!("data/cie_f3.csv"),
    include_str!("data/cie_f4.csv"),
    include_str!("data/cie_f5.csv"),
    include_str!("data/cie_f6.csv"),
    include_str!("data/cie_f7.csv"),
    include_str!("data/cie_f8.csv"),
    include_str!("data/cie_f9.csv"),
    include_str!("data/cie_f10.csv"),
    include_str!("data/cie_f11.csv"),
    include_str!("data/cie_f12.csv"),
];

/// A parsed CSV table: wavelengths (nm) and one vector per value column.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    pub nm: Vec<f32>,
    pub columns: Vec<Vec<f32>>,
}

/// Parse a CSV table with `ncols` value columns after the wavelength column.
pub fn parse_csv(text: &str, ncols: usize) -> Result<CsvTable, String> {
    let mut nm = Vec::new();
    let mut columns = vec![Vec::new(); ncols];
    let mut header_seen = false;
    for (lineno, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header_seen {
            header_seen = true;
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != ncols + 1 {
            return Err(format!(
                "line {}: expected {} columns, found {}",
                lineno + 1,
                ncols + 1,
                fields.len()
            ));
        }
        let parse = |s: &str| -> Result<f32, String> {
            s.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {}: bad number `{s}`", lineno + 1))
        };
        nm.push(parse(fields[0])?);
        for (c, f) in columns.iter_mut().zip(&fields[1..]) {
            c.push(parse(f)?);
        }
    }
    if nm.len() < 2 {
        return Err("table has fewer than 2 rows".into());
    }
    Ok(CsvTable { nm, columns })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_tables_parse() {
        let cmf = parse_csv(CMF_1931_2DEG, 3).unwrap();
        assert_eq!(cmf.nm.len(), 471);
        assert_eq!((cmf.nm[0], *cmf.nm.last().unwrap()), (360.0, 830.0));
        for t in [D65, A] {
            let t = parse_csv(t, 1).unwrap();
            assert_eq!((t.nm[0], *t.nm.last().unwrap(), t.nm.len()), (300.0, 830.0, 531));
        }
        for t in F {
            let t = parse_csv(t, 1).unwrap();
            assert_eq!((t.nm[0], *t.nm.last().unwrap(), t.nm.len()), (380.0, 780.0, 81));
        }
    }

    #[test]
    fn bad_csv_is_an_error() {
        assert!(parse_csv("h\n1,2\n", 1).is_err());
        assert!(parse_csv("h\n1,2\n2,x\n", 1).is_err());
        assert!(parse_csv("h\n1,2\n2,3,4\n", 1).is_err());
    }
}
