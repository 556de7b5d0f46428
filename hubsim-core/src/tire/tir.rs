//! Parser of TYDEX / MF-Tyre tire property files (`.tir`).
//!
//! The format: `[SECTION]` headers; `KEY = value` lines, the value a number (`9.9376e-006` and
//! `5.6519e+005` included) or a quoted string (`'PAC2002'` or `"PAC2002"`); `$` starts a
//! trailing comment (outside quotes); lines that start with `!` or `$` are comments; `{…}`
//! lines head numeric tables (`[SHAPE]`, `[DEFLECTION_LOAD_CURVE]`), whose rows of plain
//! numbers are accepted and skipped. CRLF and LF line ends. Keys are looked up per section, so a
//! key that recurs in another section is a different key. Unknown sections and keys are kept
//! and ignored by the models.
//!
//! Every problem is one [`Error::Tir`] naming the file, the line, the section and key, and what
//! is wrong.

use crate::error::{Error, Result};

/// A parsed property file: its sections in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct TirFile {
    file: String,
    sections: Vec<TirSection>,
    last_line: usize,
}

/// One `[SECTION]` of a property file.
#[derive(Debug, Clone, PartialEq)]
pub struct TirSection {
    /// Section name, upper case, without brackets.
    pub name: String,
    /// 1-based line of the header.
    pub line: usize,
    /// The `KEY = value` entries in file order.
    pub entries: Vec<TirEntry>,
}

/// One `KEY = value` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct TirEntry {
    /// Key, upper case.
    pub key: String,
    /// The value's text, without quotes and comment.
    pub value: String,
    /// True if the value was quoted.
    pub quoted: bool,
    /// 1-based line.
    pub line: usize,
}

impl TirFile {
    /// Parses the text of a property file; `file` names it in errors.
    ///
    /// Line by line: the line's text is checked, comments are skipped, and every other line is
    /// a section header, a table header, a `KEY = value` entry or a table row (a stage each). A
    /// file without any section is an error.
    ///
    /// ```
    /// use hubsim_core::tire::tir::TirFile;
    ///
    /// let text = "[MODEL]\nFITTYP = 61 $ MF 6.1\n[VERTICAL]\nFNOMIN = 4000\n";
    /// let tir = TirFile::parse(text, "example.tir")?;
    /// assert_eq!(tir.required_number("VERTICAL", "FNOMIN")?, 4000.0);
    /// assert_eq!(tir.text("MODEL", "FITTYP"), Some("61"));
    ///
    /// let e = TirFile::parse("X = 1\n", "bad.tir").unwrap_err();
    /// assert_eq!(
    ///     e.to_string(),
    ///     "bad.tir:1: X: `KEY = value` before the first [SECTION] header"
    /// );
    /// # Ok::<(), hubsim_core::Error>(())
    /// ```
    pub fn parse(text: &str, file: &str) -> Result<TirFile> {
        let mut sections: Vec<TirSection> = Vec::new();
        let mut last_line = 0;
        for (index, raw) in text.split('\n').enumerate() {
            last_line = index + 1;
            let at = LineAt {
                file,
                line: last_line,
            };
            let line = line_text(raw, &at)?;
            if line.is_empty() || line.starts_with('!') || line.starts_with('$') {
                continue;
            }
            if let Some(rest) = line.strip_prefix('[') {
                sections.push(section_header(rest, &at)?);
            } else if line.starts_with('{') {
                table_header(&sections, &at)?;
            } else if let Some((key, value)) = line.split_once('=') {
                add_entry(sections.last_mut(), key, value, &at)?;
            } else {
                table_row(sections.last(), line, &at)?;
            }
        }
        if sections.is_empty() {
            return Err(Error::Tir {
                file: file.to_string(),
                line: last_line.max(1),
                location: "syntax".into(),
                reason: "no [SECTION] found: not a tire property file".into(),
            });
        }
        Ok(TirFile {
            file: file.to_string(),
            sections,
            last_line,
        })
    }

    /// The file name given to [`TirFile::parse`].
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The sections in file order.
    pub fn sections(&self) -> &[TirSection] {
        &self.sections
    }

    /// The section of that name (upper case), if present.
    pub fn section(&self, name: &str) -> Option<&TirSection> {
        self.sections.iter().find(|s| s.name == name)
    }

    /// The entry `[section] key`, if present.
    pub fn entry(&self, section: &str, key: &str) -> Option<&TirEntry> {
        self.section(section)?.entries.iter().find(|e| e.key == key)
    }

    /// An error at `line` about `[section] key`.
    pub fn error(&self, line: usize, section: &str, key: &str, reason: impl Into<String>) -> Error {
        Error::Tir {
            file: self.file.clone(),
            line,
            location: format!("[{section}] {key}"),
            reason: reason.into(),
        }
    }

    /// A number that the file must contain.
    pub fn required_number(&self, section: &str, key: &str) -> Result<f64> {
        match self.optional_number(section, key)? {
            Some(v) => Ok(v),
            None => Err(match self.section(section) {
                Some(s) => self.error(
                    s.line,
                    section,
                    key,
                    "required coefficient is missing from this section",
                ),
                None => self.error(
                    self.last_line.max(1),
                    section,
                    key,
                    format!("required coefficient is missing: the file has no [{section}] section"),
                ),
            }),
        }
    }

    /// A number that the file may contain; an entry that is present but not a finite number is
    /// an error.
    pub fn optional_number(&self, section: &str, key: &str) -> Result<Option<f64>> {
        let Some(entry) = self.entry(section, key) else {
            return Ok(None);
        };
        match entry.value.parse::<f64>() {
            Ok(v) if v.is_finite() && !entry.quoted => Ok(Some(v)),
            _ => Err(self.error(
                entry.line,
                section,
                key,
                format!("`{}` is not a number", shorten(&entry.value)),
            )),
        }
    }

    /// A text value (quoted or not), if present.
    pub fn text(&self, section: &str, key: &str) -> Option<&str> {
        self.entry(section, key).map(|e| e.value.as_str())
    }

    /// Checks that the `[UNITS]` section, if present, declares SI units: hubsim reads the
    /// coefficients as SI and does not convert (docs/tire-files.md). `LENGTH` must be
    /// `'meter'`, `FORCE` `'newton'`, `ANGLE` `'radians'`, `MASS` `'kg'`, `TIME` `'second'` and
    /// `PRESSURE` (if given) `'pascal'`; the usual spellings of each (`'metre'`, `'m'`,
    /// `'N'`, `'radian'`, `'rad'`, `'kilogram'`, `'s'`, `'Pa'`) are accepted, in any case.
    ///
    /// ```
    /// use hubsim_core::tire::tir::TirFile;
    ///
    /// let ok = TirFile::parse("[UNITS]\nLENGTH = 'meter'\nANGLE = 'radian'\n", "si.tir")?;
    /// assert!(ok.check_si_units().is_ok());
    /// let mm = TirFile::parse("[UNITS]\nLENGTH = 'mm'\n", "mm.tir")?;
    /// assert_eq!(
    ///     mm.check_si_units().unwrap_err().to_string(),
    ///     "mm.tir:2: [UNITS] LENGTH: unit `mm` is not supported: hubsim reads SI files only \
    ///      (accepted: 'meter'); convert the file's coefficients to SI units"
    /// );
    /// # Ok::<(), hubsim_core::Error>(())
    /// ```
    pub fn check_si_units(&self) -> Result<()> {
        let Some(units) = self.section("UNITS") else {
            return Ok(());
        };
        for entry in &units.entries {
            let Some((_, accepted)) = SI_UNITS.iter().find(|(key, _)| *key == entry.key) else {
                continue;
            };
            let value = entry.value.trim();
            if !accepted.iter().any(|a| a.eq_ignore_ascii_case(value)) {
                return Err(self.error(
                    entry.line,
                    "UNITS",
                    &entry.key,
                    format!(
                        "unit `{}` is not supported: hubsim reads SI files only (accepted: '{}'); convert the file's coefficients to SI units",
                        shorten(value),
                        accepted[0]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The `[UNITS]` keys and the spellings of their SI unit (the first is the one the message
/// names).
const SI_UNITS: [(&str, &[&str]); 6] = [
    ("LENGTH", &["meter", "meters", "metre", "metres", "m"]),
    ("FORCE", &["newton", "newtons", "N"]),
    ("ANGLE", &["radians", "radian", "rad"]),
    ("MASS", &["kg", "kilogram", "kilograms"]),
    ("TIME", &["second", "seconds", "s", "sec"]),
    ("PRESSURE", &["pascal", "pascals", "Pa"]),
];

/// The file and 1-based line being parsed, for errors.
struct LineAt<'a> {
    file: &'a str,
    line: usize,
}

impl LineAt<'_> {
    /// An error on this line at `location` (`syntax`, `[SECTION]` or `[SECTION] KEY`).
    fn error(&self, location: &str, reason: String) -> Error {
        Error::Tir {
            file: self.file.to_string(),
            line: self.line,
            location: location.to_string(),
            reason,
        }
    }
}

/// The text of one raw line, without its CR and surrounding blanks; a control character other
/// than a tab means the file is not text.
fn line_text<'a>(raw: &'a str, at: &LineAt) -> Result<&'a str> {
    let line = raw.strip_suffix('\r').unwrap_or(raw);
    if let Some(c) = line.chars().find(|c| c.is_control() && *c != '\t') {
        return Err(at.error(
            "syntax",
            format!(
                "unexpected control character U+{:04X}: not a text property file",
                c as u32
            ),
        ));
    }
    Ok(line.trim())
}

/// A `[SECTION]` header (`rest` is the line after its `[`), with an optional `$` comment: a
/// new, empty section named in upper case.
fn section_header(rest: &str, at: &LineAt) -> Result<TirSection> {
    let header = strip_comment(rest).trim_end();
    let Some(name) = header.strip_suffix(']') else {
        return Err(at.error(
            "syntax",
            format!("section header `[{rest}` has no closing `]`"),
        ));
    };
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(at.error("syntax", format!("`[{name}]` is not a valid section name")));
    }
    Ok(TirSection {
        name: name.to_ascii_uppercase(),
        line: at.line,
        entries: Vec::new(),
    })
}

/// A `{…}` table header: accepted (and skipped) inside a section only.
fn table_header(sections: &[TirSection], at: &LineAt) -> Result<()> {
    if sections.is_empty() {
        return Err(at.error("syntax", "table header outside any [SECTION]".into()));
    }
    Ok(())
}

/// A `KEY = value` line (split at its first `=`) added to the current `section`: the key must
/// be valid, the value one quoted string or bare token, and the key new in the section.
fn add_entry(section: Option<&mut TirSection>, key: &str, value: &str, at: &LineAt) -> Result<()> {
    let key = key.trim().to_ascii_uppercase();
    let Some(section) = section else {
        return Err(at.error(
            &key,
            "`KEY = value` before the first [SECTION] header".into(),
        ));
    };
    let location = format!("[{}] {}", section.name, key);
    if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(at.error(&location, format!("`{key}` is not a valid key")));
    }
    let (value, quoted) = parse_value(value).map_err(|reason| at.error(&location, reason))?;
    if let Some(previous) = section.entries.iter().find(|e| e.key == key) {
        return Err(at.error(
            &location,
            format!(
                "key given twice in this section (first on line {})",
                previous.line
            ),
        ));
    }
    section.entries.push(TirEntry {
        key,
        value,
        quoted,
        line: at.line,
    });
    Ok(())
}

/// Any other line: a row of finite numbers inside a section (a table's row, skipped), else an
/// error that says what was expected.
fn table_row(section: Option<&TirSection>, line: &str, at: &LineAt) -> Result<()> {
    let numeric_row = line
        .split_whitespace()
        .all(|token| token.parse::<f64>().is_ok_and(f64::is_finite));
    match section {
        Some(_) if numeric_row => Ok(()),
        Some(section) => Err(at.error(
            &format!("[{}]", section.name),
            format!("cannot read `{}`: expected `KEY = value`, a table row of numbers, a [SECTION] header or a comment", shorten(line)),
        )),
        None => Err(at.error(
            "syntax",
            format!("cannot read `{}` before the first [SECTION] header", shorten(line)),
        )),
    }
}

/// Removes a trailing `$` comment (the file has no quotes in section headers).
fn strip_comment(s: &str) -> &str {
    s.split_once('$').map_or(s, |(head, _)| head)
}

/// Parses the right-hand side of `KEY = value`: a quoted string or a bare token, followed by
/// nothing but an optional `$` comment.
fn parse_value(rhs: &str) -> std::result::Result<(String, bool), String> {
    let rhs = rhs.trim_start();
    if let Some(quote) = rhs.chars().next().filter(|c| *c == '\'' || *c == '"') {
        let body = &rhs[1..];
        let Some(end) = body.find(quote) else {
            return Err(format!("unterminated quoted string `{}`", shorten(rhs)));
        };
        let rest = strip_comment(&body[end + 1..]).trim();
        if !rest.is_empty() {
            return Err(format!(
                "unexpected `{}` after the quoted value",
                shorten(rest)
            ));
        }
        return Ok((body[..end].to_string(), true));
    }
    let value = strip_comment(rhs).trim();
    if value.is_empty() {
        return Err("no value after `=`".into());
    }
    if value.split_whitespace().count() > 1 {
        return Err(format!("`{}` is not one value", shorten(value)));
    }
    Ok((value.to_string(), false))
}

/// At most 40 characters of `s`, for error messages.
fn shorten(s: &str) -> String {
    if s.chars().count() <= 40 {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(40).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "!comment\r\n[MODEL]\r\nFITTYP = 61 $ version\r\nTYRESIDE = 'LEFT' $ side\r\n\
        [SHAPE]\r\n{radial width}\r\n 1.0 0.0\r\n[LONGITUDINAL_COEFFICIENTS]\r\nPDX3 = 9.9376e-006\r\n\
        PKX1=5.6519e+005\r\n[LATERAL_COEFFICIENTS]\r\nPDX3 = 2\r\n";

    #[test]
    fn parses_values_comments_crlf_and_exponents() {
        let f = TirFile::parse(SAMPLE, "s.tir").expect("parses");
        assert_eq!(
            f.optional_number("MODEL", "FITTYP").expect("ok"),
            Some(61.0)
        );
        assert_eq!(f.text("MODEL", "TYRESIDE"), Some("LEFT"));
        assert_eq!(
            f.required_number("LONGITUDINAL_COEFFICIENTS", "PDX3")
                .expect("ok"),
            9.9376e-6
        );
        assert_eq!(
            f.required_number("LONGITUDINAL_COEFFICIENTS", "PKX1")
                .expect("ok"),
            5.6519e5
        );
        // The same key in another section is another value.
        assert_eq!(
            f.required_number("LATERAL_COEFFICIENTS", "PDX3")
                .expect("ok"),
            2.0
        );
    }

    #[test]
    fn errors_name_file_line_section_and_key() {
        let f = TirFile::parse(SAMPLE, "s.tir").expect("parses");
        let e = f
            .required_number("LONGITUDINAL_COEFFICIENTS", "PCX1")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "s.tir:8: [LONGITUDINAL_COEFFICIENTS] PCX1: required coefficient is missing from this section"
        );
        let e = f
            .required_number("MODEL", "TYRESIDE")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.tir:4: [MODEL] TYRESIDE:") && e.contains("not a number"),
            "{e}"
        );
        let e = TirFile::parse("[A]\nX = 1.2.3\n", "g.tir")
            .expect("parses")
            .required_number("A", "X")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "g.tir:2: [A] X: `1.2.3` is not a number");
    }

    #[test]
    fn rejects_junk() {
        for (text, needle) in [
            ("[A\nX=1", "no closing"),
            ("[A]\nX = 'abc\n", "unterminated"),
            ("[A]\nX =\n", "no value"),
            ("[A]\nX = 1\nX = 2\n", "twice"),
            ("[A]\n\u{1}\u{2}garbage\n", "control character"),
            ("[A]\nhello world\n", "cannot read"),
            ("X = 1\n", "before the first"),
            ("! only comments\n", "no [SECTION]"),
        ] {
            let e = TirFile::parse(text, "j.tir").unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?} → {e}");
            assert!(e.starts_with("j.tir:"), "{e}");
            assert!(!e.contains('\n'), "one line: {e}");
        }
    }
}
