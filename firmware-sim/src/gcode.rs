//! A small G-code subset, read line by line without allocation (docs/FIRMWARE.md):
//!
//! | word | meaning |
//! |---|---|
//! | `G0` | rapid linear move (at [`RAPID_MM_PER_MIN`]) |
//! | `G1` | linear move at the feed `F` |
//! | `G2`, `G3` | clockwise / counter-clockwise arc in the active plane, centre offsets `I J K` from the start (incremental, as LinuxCNC's default), a full circle when the end is the start; the third axis may move (helix) |
//! | `G4 P…` | dwell, seconds |
//! | `G17`, `G18`, `G19` | arc plane XY, ZX, YZ |
//! | `G20`, `G21` | inches, millimetres |
//! | `G90` | absolute coordinates (the only mode) |
//! | `G94` | feed per minute (the only mode) |
//! | `X Y Z` | the spindle nose in M; `A B C` the orientation, degrees (R = Rz(C)·Ry(B)·Rx(A)) |
//! | `F` | feed, length units per minute (along the XYZ path; degrees per minute for a pure rotation) |
//! | `M0`, `M1` | pause (the simulator continues) |
//! | `M2`, `M30` | end of program |
//! | `N…` | line number (ignored) |
//!
//! Comments in parentheses or after `;`. Anything else is an error naming the line.

use core::fmt;

/// Rapid feed (G0), mm per minute.
pub const RAPID_MM_PER_MIN: f64 = 5000.0;

/// The arc plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// G17: XY, axis Z.
    Xy,
    /// G18: ZX, axis Y.
    Zx,
    /// G19: YZ, axis X.
    Yz,
}

impl Plane {
    /// The (first, second, normal) axis indices of the plane: a counter-clockwise arc turns
    /// from the first towards the second, seen from the normal's positive side.
    #[must_use]
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Self::Xy => (0, 1, 2),
            Self::Zx => (2, 0, 1),
            Self::Yz => (1, 2, 0),
        }
    }
}

/// What a program line does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// A straight move of the nose and orientation from `from` to `to` (X Y Z mm, A B C
    /// degrees) at `feed_mm_per_min`.
    Line {
        /// Start.
        from: [f64; 6],
        /// End.
        to: [f64; 6],
        /// Feed, mm per minute (degrees per minute for a pure rotation).
        feed_mm_per_min: f64,
    },
    /// An arc (or helix) from `from` to `to` about `centre` in `plane`.
    Arc {
        /// Start.
        from: [f64; 6],
        /// End.
        to: [f64; 6],
        /// Centre, mm (the plane's two coordinates matter).
        centre: [f64; 3],
        /// The plane.
        plane: Plane,
        /// Clockwise (G2).
        clockwise: bool,
        /// Feed, mm per minute.
        feed_mm_per_min: f64,
    },
    /// Hold the pose for `seconds`.
    Dwell {
        /// The pose held.
        at: [f64; 6],
        /// Duration, s.
        seconds: f64,
    },
    /// End of program.
    End,
}

/// Why a program line was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ProgramErrorKind {
    /// A letter hexcal's subset does not have.
    UnknownWord(char),
    /// A G or M code outside the subset.
    UnsupportedCode(char, u32),
    /// A word without a valid, finite number.
    BadNumber(char),
    /// A comment opened and not closed on the line.
    UnclosedComment,
    /// A feed move before any feed was given, or a feed ≤ 0.
    NoFeed,
    /// An arc without a centre offset in its plane, or of zero radius.
    BadArc,
    /// An arc whose end is not on its circle (radius differs by more than 1 µm + 1e-6 r).
    ArcEndOffCircle,
    /// G4 without a non-negative P.
    BadDwell,
    /// A line after the program's end.
    AfterEnd,
    /// More than [`MAX_LINE_BYTES`] bytes outside comments.
    LineTooLong,
}

/// Longest line the interpreter reads, bytes outside comments (it keeps no allocation).
pub const MAX_LINE_BYTES: usize = 256;

/// A refused line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgramError {
    /// The line (from 1).
    pub line: usize,
    /// What is wrong.
    pub kind: ProgramErrorKind,
}

impl fmt::Display for ProgramError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: ", self.line)?;
        match self.kind {
            ProgramErrorKind::UnknownWord(c) => write!(f, "unknown word `{c}`"),
            ProgramErrorKind::UnsupportedCode(c, n) => write!(f, "{c}{n} is not in the supported subset"),
            ProgramErrorKind::BadNumber(c) => write!(f, "`{c}` needs a finite number"),
            ProgramErrorKind::UnclosedComment => write!(f, "comment not closed"),
            ProgramErrorKind::NoFeed => write!(f, "a feed move needs a positive F first"),
            ProgramErrorKind::BadArc => write!(f, "an arc needs a non-zero centre offset in its plane (I J K)"),
            ProgramErrorKind::ArcEndOffCircle => write!(f, "the arc's end is not on its circle"),
            ProgramErrorKind::BadDwell => write!(f, "G4 needs P seconds ≥ 0"),
            ProgramErrorKind::AfterEnd => write!(f, "a move after the end of the program (M2/M30)"),
            ProgramErrorKind::LineTooLong => write!(f, "longer than {MAX_LINE_BYTES} bytes outside comments"),
        }
    }
}

impl core::error::Error for ProgramError {}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Motion {
    Rapid,
    Linear,
    Arc { clockwise: bool },
}

/// The interpreter's modal state and position.
#[derive(Clone, Debug, PartialEq)]
pub struct Interpreter {
    position: [f64; 6],
    motion: Motion,
    plane: Plane,
    mm_per_unit: f64,
    feed: Option<f64>,
    ended: bool,
}

/// The words of one line, each letter at most once (the last one counts).
#[derive(Default)]
struct Words {
    values: [Option<f64>; 26],
    g: [Option<u32>; 4],
    m: Option<u32>,
}

fn number(text: &str, letter: char, line: usize) -> Result<f64, ProgramError> {
    match decimal(text) {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(ProgramError { line, kind: ProgramErrorKind::BadNumber(letter) }),
    }
}

/// Exact powers of ten up to 10²² (each exactly representable in f64).
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// A G-code decimal number (`[+-]digits[.digits]`, at most 19 significant digits, at most
/// 22 after the point). Up to 15 digits the result is correctly rounded (the digits form an
/// integer m < 2⁵³, exact in f64, and m / 10^k is one IEEE division of two exact values);
/// beyond, m itself rounds once more (within 2.2e-16 relative). `None` for anything else
/// (exponents are not G-code). Written out, not `str::parse`, so that the no_panic check
/// can prove it (core's float parser keeps panic paths).
fn decimal(text: &str) -> Option<f64> {
    let (negative, digits) = match text.as_bytes().first() {
        Some(b'-') => (true, text.get(1..)?),
        Some(b'+') => (false, text.get(1..)?),
        _ => (false, text),
    };
    let (mut mantissa, mut significant, mut fraction, mut seen_point, mut any) = (0u64, 0usize, 0usize, false, false);
    for b in digits.bytes() {
        match b {
            b'0'..=b'9' => {
                any = true;
                if mantissa == 0 && b == b'0' && !seen_point {
                    continue;
                }
                if mantissa > 0 || b != b'0' {
                    significant += 1;
                }
                if significant > 19 {
                    return None;
                }
                mantissa = mantissa * 10 + u64::from(b - b'0');
                if seen_point {
                    fraction += 1;
                }
            }
            b'.' if !seen_point => seen_point = true,
            _ => return None,
        }
    }
    if !any {
        return None;
    }
    let value = mantissa as f64 / *POWERS_OF_TEN.get(fraction)?;
    Some(if negative { -value } else { value })
}

fn code(v: f64, letter: char, line: usize) -> Result<u32, ProgramError> {
    if (0.0..=1000.0).contains(&v) && libm::trunc(v) == v {
        Ok(v as u32)
    } else {
        Err(ProgramError { line, kind: ProgramErrorKind::BadNumber(letter) })
    }
}

/// Component `k` of `v`, NaN past the end (which every check then refuses).
fn at<const N: usize>(v: &[f64; N], k: usize) -> f64 {
    v.get(k).copied().unwrap_or(f64::NAN)
}

/// The line without its comments.
fn strip_comments(text: &str, line: usize, out: &mut [u8; MAX_LINE_BYTES]) -> Result<usize, ProgramError> {
    let mut n = 0;
    let mut depth = 0;
    for b in text.bytes() {
        match b {
            b';' if depth == 0 => break,
            b'(' => depth += 1,
            b')' if depth > 0 => depth -= 1,
            _ if depth > 0 => {}
            b => match out.get_mut(n) {
                Some(slot) => {
                    *slot = b.to_ascii_uppercase();
                    n += 1;
                }
                None => return Err(ProgramError { line, kind: ProgramErrorKind::LineTooLong }),
            },
        }
    }
    if depth > 0 { Err(ProgramError { line, kind: ProgramErrorKind::UnclosedComment }) } else { Ok(n) }
}

fn words(text: &str, line: usize) -> Result<Words, ProgramError> {
    let mut buf = [0u8; MAX_LINE_BYTES];
    let n = strip_comments(text, line, &mut buf)?;
    let clean = core::str::from_utf8(buf.get(..n).unwrap_or(&[])).unwrap_or("");
    let mut w = Words::default();
    let mut rest = clean.trim_start();
    while let Some(letter) = rest.chars().next() {
        if !letter.is_ascii_alphabetic() {
            return Err(ProgramError { line, kind: ProgramErrorKind::UnknownWord(letter) });
        }
        let after = rest.get(1..).unwrap_or("").trim_start();
        let end = after.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(after.len());
        let (num, tail) = (after.get(..end).unwrap_or(""), after.get(end..).unwrap_or(""));
        let v = number(num.trim(), letter, line)?;
        match letter {
            'G' => {
                let c = code(v, 'G', line)?;
                match w.g.iter_mut().find(|s| s.is_none()) {
                    Some(slot) => *slot = Some(c),
                    None => return Err(ProgramError { line, kind: ProgramErrorKind::UnsupportedCode('G', c) }),
                }
            }
            'M' => w.m = Some(code(v, 'M', line)?),
            'N' => {}
            'X' | 'Y' | 'Z' | 'A' | 'B' | 'C' | 'I' | 'J' | 'K' | 'F' | 'P' => {
                if let Some(slot) = w.values.get_mut((letter as u8 - b'A') as usize) {
                    *slot = Some(v);
                }
            }
            other => return Err(ProgramError { line, kind: ProgramErrorKind::UnknownWord(other) }),
        }
        rest = tail.trim_start();
    }
    Ok(w)
}

impl Interpreter {
    /// At `home` (X Y Z mm, A B C degrees), millimetres, XY plane, G1, no feed.
    #[must_use]
    pub fn new(home: [f64; 6]) -> Self {
        Self { position: home, motion: Motion::Linear, plane: Plane::Xy, mm_per_unit: 1.0, feed: None, ended: false }
    }

    /// The position after the lines read so far.
    #[must_use]
    pub fn position(&self) -> [f64; 6] {
        self.position
    }

    fn value(&self, w: &Words, letter: char) -> Option<f64> {
        w.values.get((letter as u8 - b'A') as usize).copied().flatten()
    }

    /// Reads line `line` (from 1): `Ok(None)` for a line that moves nothing.
    ///
    /// # Errors
    /// [`ProgramError`] naming the line.
    pub fn read(&mut self, line: usize, text: &str) -> Result<Option<Segment>, ProgramError> {
        let err = |kind| ProgramError { line, kind };
        let w = words(text, line)?;
        let mut dwell = false;
        for g in w.g.iter().flatten() {
            match g {
                0 => self.motion = Motion::Rapid,
                1 => self.motion = Motion::Linear,
                2 => self.motion = Motion::Arc { clockwise: true },
                3 => self.motion = Motion::Arc { clockwise: false },
                4 => dwell = true,
                17 => self.plane = Plane::Xy,
                18 => self.plane = Plane::Zx,
                19 => self.plane = Plane::Yz,
                20 => self.mm_per_unit = 25.4,
                21 => self.mm_per_unit = 1.0,
                90 | 94 => {}
                other => return Err(err(ProgramErrorKind::UnsupportedCode('G', *other))),
            }
        }
        if let Some(f) = self.value(&w, 'F') {
            if f <= 0.0 {
                return Err(err(ProgramErrorKind::NoFeed));
            }
            self.feed = Some(f * self.mm_per_unit);
        }
        let moves = ['X', 'Y', 'Z', 'A', 'B', 'C'].iter().any(|c| self.value(&w, *c).is_some());
        if self.ended && (moves || dwell) {
            return Err(err(ProgramErrorKind::AfterEnd));
        }
        match w.m {
            None | Some(0 | 1) => {}
            Some(2 | 30) => {
                self.ended = true;
                return Ok(Some(Segment::End));
            }
            Some(other) => return Err(err(ProgramErrorKind::UnsupportedCode('M', other))),
        }
        if dwell {
            return match self.value(&w, 'P') {
                Some(p) if p >= 0.0 => Ok(Some(Segment::Dwell { at: self.position, seconds: p })),
                _ => Err(err(ProgramErrorKind::BadDwell)),
            };
        }
        if !moves {
            return Ok(None);
        }
        let from = self.position;
        let mut to = from;
        for (k, c) in ['X', 'Y', 'Z', 'A', 'B', 'C'].iter().enumerate() {
            if let (Some(v), Some(slot)) = (self.value(&w, *c), to.get_mut(k)) {
                *slot = if k < 3 { v * self.mm_per_unit } else { v };
            }
        }
        let segment = match self.motion {
            Motion::Rapid => Segment::Line { from, to, feed_mm_per_min: RAPID_MM_PER_MIN },
            Motion::Linear => {
                let feed = self.feed.ok_or(err(ProgramErrorKind::NoFeed))?;
                Segment::Line { from, to, feed_mm_per_min: feed }
            }
            Motion::Arc { clockwise } => {
                let feed = self.feed.ok_or(err(ProgramErrorKind::NoFeed))?;
                let centre = self.arc_centre(&w, &from, &to).map_err(err)?;
                Segment::Arc { from, to, centre, plane: self.plane, clockwise, feed_mm_per_min: feed }
            }
        };
        self.position = to;
        Ok(Some(segment))
    }

    /// The arc's centre from the I J K offsets, checked against the end point.
    fn arc_centre(&self, w: &Words, from: &[f64; 6], to: &[f64; 6]) -> Result<[f64; 3], ProgramErrorKind> {
        let (a, b, _) = self.plane.axes();
        let offsets = [self.value(w, 'I'), self.value(w, 'J'), self.value(w, 'K')];
        let off = |k: usize| offsets.get(k).copied().flatten().unwrap_or(0.0) * self.mm_per_unit;
        let centre: [f64; 3] = core::array::from_fn(|k| at(from, k) + off(k));
        let r0 = libm::hypot(at(from, a) - at(&centre, a), at(from, b) - at(&centre, b));
        let r1 = libm::hypot(at(to, a) - at(&centre, a), at(to, b) - at(&centre, b));
        if r0.is_nan() || r0 <= 1e-9 {
            return Err(ProgramErrorKind::BadArc);
        }
        if r1.is_nan() || (r0 - r1).abs() > 1e-3 + 1e-6 * r0 {
            return Err(ProgramErrorKind::ArcEndOffCircle);
        }
        Ok(centre)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn run(lines: &[&str]) -> Result<std::vec::Vec<Segment>, ProgramError> {
        let mut i = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
        let mut out = std::vec::Vec::new();
        for (k, l) in lines.iter().enumerate() {
            if let Some(s) = i.read(k + 1, l)? {
                out.push(s);
            }
        }
        Ok(out)
    }

    #[test]
    fn moves_arcs_units_and_comments() {
        let s = run(&[
            "N10 G21 G90 (metric) G17",
            "G1 X10 Y-5 F1200 ; a comment",
            "G20 G1 X1",
            "G2 X1 Y-0.19685 I0 J0.5 F10",
            "G4 P0.25",
            "M0",
            "M30",
        ])
        .unwrap();
        assert_eq!(s.len(), 5);
        assert_eq!(
            s[0],
            Segment::Line {
                from: [0.0, 0.0, 400.0, 0.0, 0.0, 0.0],
                to: [10.0, -5.0, 400.0, 0.0, 0.0, 0.0],
                feed_mm_per_min: 1200.0
            }
        );
        match s[1] {
            Segment::Line { to, feed_mm_per_min, .. } => {
                assert!((to[0] - 25.4).abs() < 1e-12 && (feed_mm_per_min - 1200.0).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        match s[2] {
            Segment::Arc { centre, clockwise, plane, feed_mm_per_min, .. } => {
                assert!(clockwise && plane == Plane::Xy && (feed_mm_per_min - 254.0).abs() < 1e-9);
                assert!((centre[0] - 25.4).abs() < 1e-12 && (centre[1] - (-5.0 + 12.7)).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(s[3], Segment::Dwell { seconds, .. } if seconds == 0.25));
        assert_eq!(s[4], Segment::End);
    }

    #[test]
    fn decimals_are_read_as_the_standard_parser_reads_them() {
        for text in
            ["0", "-0.5", "+12.25", "400", "0.05", "123.456789", "-0.000001", "3.14159265358979", "007.50", "1.", ".5"]
        {
            assert_eq!(decimal(text), text.parse::<f64>().ok(), "{text}");
        }
        assert_eq!(decimal("1.5.5"), None);
        assert_eq!(decimal("-"), None);
        assert_eq!(decimal(""), None);
    }

    #[test]
    fn bad_lines_name_their_line_and_fault() {
        let kind = |lines: &[&str]| run(lines).unwrap_err();
        assert_eq!(kind(&["G1 X1"]), ProgramError { line: 1, kind: ProgramErrorKind::NoFeed });
        assert_eq!(kind(&["G1 X1 F10", "G91"]).kind, ProgramErrorKind::UnsupportedCode('G', 91));
        assert_eq!(kind(&["G1 X1 F10", "", "Q5"]), ProgramError { line: 3, kind: ProgramErrorKind::UnknownWord('Q') });
        assert_eq!(kind(&["G1 Xabc F10"]).kind, ProgramErrorKind::BadNumber('X'));
        assert_eq!(kind(&["G1 X1.5.5 F10"]).kind, ProgramErrorKind::BadNumber('X'));
        let long = std::format!("G1 X1 F10 {}", "X1 ".repeat(100));
        assert_eq!(kind(&[long.as_str()]).kind, ProgramErrorKind::LineTooLong);
        assert_eq!(kind(&["G1 X1e3 F10"]).kind, ProgramErrorKind::UnknownWord('E'));
        assert_eq!(kind(&["G1 X12345678901234567890 F10"]).kind, ProgramErrorKind::BadNumber('X'));
        assert_eq!(kind(&["G1 X. F10"]).kind, ProgramErrorKind::BadNumber('X'));
        assert_eq!(kind(&["G1 X1 (open F10"]).kind, ProgramErrorKind::UnclosedComment);
        assert_eq!(kind(&["G2 X10 F10"]).kind, ProgramErrorKind::BadArc);
        assert_eq!(kind(&["G2 X30 I10 F10"]).kind, ProgramErrorKind::ArcEndOffCircle);
        assert_eq!(kind(&["G4"]).kind, ProgramErrorKind::BadDwell);
        assert_eq!(kind(&["G1 X1 F-5"]).kind, ProgramErrorKind::NoFeed);
        assert_eq!(kind(&["M2", "G1 X1 F10"]).kind, ProgramErrorKind::AfterEnd);
        assert_eq!(kind(&["M6"]).kind, ProgramErrorKind::UnsupportedCode('M', 6));
        assert_eq!(kind(&["G1.5 X1"]).kind, ProgramErrorKind::BadNumber('G'));
        let text = std::format!("{}", kind(&["G1 X1 F10", "G91"]));
        assert_eq!(text, "line 2: G91 is not in the supported subset");
    }
}
