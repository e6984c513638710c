//! The header of a delimited file: found (after a preamble or comment lines), its columns
//! matched to the sample's slots once ([`CsvReader::new`]), and a reader continued on the
//! same columns for another part of the file ([`CsvReader::continuation`]).

use super::*;

impl<R: BufRead> CsvReader<R> {
    /// Read the header of `input` (`path` names it in messages) and match its columns: PyShoe's
    /// names (`pyshoe`), `spec.columns`, or the plain `t_s,ax,ay,az,gx,gy,gz`; an optional
    /// `stance` (PyShoe: `zv_shoe_opt`) column and truth position `gt_n_m,gt_e_m,gt_d_m`
    /// (PyShoe: `gt_x_m,gt_y_m,gt_z_m`).
    ///
    /// # Errors
    /// [`Error::Parse`] for an empty input, a duplicate column name, or an input column that is
    /// missing or matched more than once; [`Error::Io`] if it cannot be read.
    pub fn new(path: &Path, input: R, pyshoe: bool, spec: &InputSpec) -> Result<Self> {
        let mut r = Self {
            path: path.to_path_buf(),
            input,
            line_no: 0,
            header_line: 0,
            buf: Vec::with_capacity(256),
            delim: None,
            names: Vec::new(),
            slot_of: Vec::new(),
            has_stance: false,
            has_truth: false,
            skip_empty_rows: spec.skip_empty_rows,
            skipped: 0,
            warnings: Vec::new(),
            notes: Vec::new(),
            noted: [false; 3],
            time_unit: (!matches!(spec.time_unit, input::TimeUnit::Auto | input::TimeUnit::S))
                .then_some(spec.time_unit),
            done: false,
            tail: true,
            comment: spec
                .comment
                .as_ref()
                .filter(|c| !c.is_empty())
                .map(|c| c.as_bytes().to_vec()),
            time_wrap: spec.time_wrap,
            wrap_offset: 0.0,
            prev: None,
            prev_buf: Vec::with_capacity(256),
            duplicates: 0,
            first_duplicate: None,
        };
        for k in 0..spec.skip_rows {
            let got = line::read_line(&mut r.input, &mut r.buf, path)?;
            // A skipped line longer than the bound is skipped whole, a bounded piece at a time.
            let mut piece = got;
            while piece == Line::TooLong && r.buf.last() != Some(&b'\n') {
                piece = line::read_line(&mut r.input, &mut r.buf, path)?;
            }
            if got == Line::End {
                return Err(perr(
                    path,
                    k + 1,
                    "--skip-rows",
                    format!(
                        "the file has {k} lines, fewer than the {} to skip",
                        spec.skip_rows
                    ),
                ));
            }
            r.line_no += 1;
        }
        if !r.next_line()? {
            return Err(perr(path, r.line_no.max(1), "header", "empty file"));
        }
        let hl = r.line_no;
        r.header_line = hl;
        let header = r.line_str()?.to_string();
        let header = header.strip_prefix('\u{feff}').unwrap_or(&header);
        if header.contains('\r') {
            return Err(perr(
                path,
                hl,
                "header",
                "the lines end in a bare carriage return (CR, as classic Mac OS wrote them): convert the line ends to LF or CRLF",
            ));
        }
        r.delim = delimiter(header).map(|c| c as u8);
        // Quoted names, as spreadsheets write them, are their text.
        let names: Vec<String> = fields(header, r.delim)
            .map(|f| unquote(f.as_bytes()))
            .map(|f| String::from_utf8_lossy(f).into_owned())
            .collect();
        if names.len() > MAX_COLUMNS {
            return Err(perr(
                path,
                hl,
                "header",
                format!(
                    "{} columns, more than {MAX_COLUMNS}: not the header of an IMU record",
                    names.len()
                ),
            ));
        }
        let mut seen = std::collections::HashMap::with_capacity(names.len());
        for (j, n) in names.iter().enumerate() {
            if let Some(i) = seen.insert(n.as_str(), j) {
                return Err(perr(
                    path,
                    hl,
                    n.as_str(),
                    format!(
                        "column name `{n}` appears twice (columns {} and {})",
                        i + 1,
                        j + 1
                    ),
                ));
            }
        }
        let defaults: [&str; 7] = if pyshoe {
            [
                "t_s", "ax_mps2", "ay_mps2", "az_mps2", "gx_rps", "gy_rps", "gz_rps",
            ]
        } else {
            ["t_s", "ax", "ay", "az", "gx", "gy", "gz"]
        };
        let patterns: Vec<String> = match &spec.columns {
            Some(c) => c.names.to_vec(),
            None => defaults.iter().map(|s| s.to_string()).collect(),
        };
        let mut slot_of = vec![NO_SLOT; names.len()];
        for (k, w) in patterns.iter().enumerate() {
            let found: Vec<usize> = names
                .iter()
                .enumerate()
                .filter(|(_, n)| ColumnMap::matches(w, n))
                .map(|(i, _)| i)
                .collect();
            match found[..] {
                [i] if slot_of[i] != NO_SLOT => {
                    return Err(perr(
                        path,
                        hl,
                        w.as_str(),
                        format!(
                            "column `{}` is named for both input {} and input {}: give each input its own column in --columns",
                            names[i],
                            input::INPUTS[slot_of[i] as usize],
                            input::INPUTS[k]
                        ),
                    ))
                }
                [i] => slot_of[i] = k as u8,
                [] => {
                    let hint = r.find_header(w, &names)?;
                    return Err(perr(
                        path,
                        hl,
                        w.as_str(),
                        format!(
                            "header lacks column `{w}` for input {} (has: {}); the inputs are {} (s, m/s², rad/s), or name yours with --columns t=NAME,ax=NAME,…{hint}",
                            input::INPUTS[k],
                            shown(&names.join(", ")),
                            defaults.join(", ")
                        ),
                    ))
                }
                _ => {
                    return Err(perr(
                        path,
                        hl,
                        w.as_str(),
                        format!(
                            "`{w}` matches several columns ({}) for input {}",
                            found
                                .iter()
                                .map(|i| names[*i].as_str())
                                .collect::<Vec<_>>()
                                .join(", "),
                            input::INPUTS[k]
                        ),
                    ))
                }
            }
        }
        let col = |n: &str| names.iter().position(|c| c == n);
        // A column already taken by an input is not read again as stance or truth.
        let free = |c: Option<usize>, slot_of: &[u8]| c.filter(|&i| slot_of[i] == NO_SLOT);
        if let Some(c) = free(col(if pyshoe { "zv_shoe_opt" } else { "stance" }), &slot_of) {
            slot_of[c] = SLOT_STANCE as u8;
            r.has_stance = true;
        }
        let gt = if pyshoe {
            [col("gt_x_m"), col("gt_y_m"), col("gt_z_m")]
        } else {
            [col("gt_n_m"), col("gt_e_m"), col("gt_d_m")]
        };
        if gt.iter().all(|c| free(*c, &slot_of).is_some()) {
            for (k, c) in gt.iter().enumerate() {
                slot_of[c.expect("checked")] = (SLOT_TRUTH + k) as u8;
            }
            r.has_truth = true;
        }
        r.names = names;
        r.slot_of = slot_of;
        Ok(r)
    }

    /// A reader of the same file's columns over `input`, the rest of the file from just after
    /// line `line_no` (1-based: its first line is number `line_no + 1`), for reading the parts
    /// of a file apart.
    pub fn continuation<R2: BufRead>(&self, input: R2, line_no: usize) -> CsvReader<R2> {
        CsvReader {
            path: self.path.clone(),
            input,
            line_no,
            header_line: self.header_line,
            buf: Vec::with_capacity(256),
            delim: self.delim,
            names: self.names.clone(),
            slot_of: self.slot_of.clone(),
            has_stance: self.has_stance,
            has_truth: self.has_truth,
            skip_empty_rows: self.skip_empty_rows,
            skipped: 0,
            warnings: Vec::new(),
            notes: Vec::new(),
            noted: [false; 3],
            time_unit: self.time_unit,
            done: false,
            tail: true,
            comment: self.comment.clone(),
            time_wrap: self.time_wrap,
            wrap_offset: 0.0,
            prev: None,
            prev_buf: Vec::with_capacity(256),
            duplicates: 0,
            first_duplicate: None,
        }
    }

    /// Its input is a part of the file that other lines follow: a short last line is an error
    /// as anywhere else, not a truncated end.
    pub fn followed(mut self) -> Self {
        self.tail = false;
        self
    }

    /// After a header line without column `w` (its fields `tried`): the line among the next
    /// [`HEADER_SEARCH_LINES`] that has it, as a hint naming `--skip-rows`, or the lines tried.
    fn find_header(&mut self, w: &str, tried: &[String]) -> Result<String> {
        let first = self.line_no;
        for _ in 0..HEADER_SEARCH_LINES {
            if !self.next_line()? {
                break;
            }
            let line = String::from_utf8_lossy(&self.buf).into_owned();
            let line = line.strip_prefix('\u{feff}').unwrap_or(&line);
            let delim = delimiter(line).map(|c| c as u8);
            if fields(line, delim).any(|f| ColumnMap::matches(w, f)) {
                return Ok(format!(
                    "; line {} holds a header with `{w}` ({}): skip the {} lines before it with --skip-rows {}",
                    self.line_no,
                    shown(line),
                    self.line_no - 1,
                    self.line_no - 1
                ));
            }
        }
        Ok(format!(
            "; no header with `{w}` in lines {first} to {} either (line {first}: {})",
            self.line_no,
            shown(&tried.join(" "))
        ))
    }
}
