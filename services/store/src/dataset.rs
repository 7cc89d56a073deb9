//! Data sets of (attributes, action) instances from stored sessions, written as ARFF (the
//! reference files' exact header) or CSV, and ARFF files imported back as sessions.

use crate::reader::{read_cycles, ReadMode, RecordedCycle};
use crate::schema::{Action, ActionLabel, CycleRecord, Percept, Side};
use crate::{SessionFilter, SessionId, SessionMeta, SessionRow, SessionStatus, Store, StoreError};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;
use touchline_schema::TABLE2_ATTRIBUTES;

/// Which instances a data set holds and what they hold beyond the 14 Table 2 attributes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DatasetOptions {
    /// Add every memory attribute present in the selected percepts (sorted by name), after
    /// the Table 2 attributes and before the class.
    pub with_memory: bool,
    /// Pair each action with the percept this many cycles before it, in the same session and
    /// episode (a person reacts to what they saw a moment ago); an action whose lagged percept
    /// falls before its episode's first recorded cycle, or in a cycle that was not recorded,
    /// is left out. 0 pairs each action with its own cycle's percept.
    pub lag_cycles: u32,
    /// With a lag, read the lagged percept as the player knows it when it acts: turned by
    /// the player's own `turn10` / `turnminus10` of the cycles in between (an efference copy:
    /// a person reacting to what they saw a moment ago knows which way they turned since).
    /// `Angle` turns with them and every relative angle (`Angle_Ball`, `Angle_Opposite1`,
    /// `Angle_Opposite2`, `Angle_Opponent_goal`) the other way, by 10 degrees a turn; see
    /// [`turned_value`]. Without it the same lagged view stands for different situations
    /// (before or after the turns the player already made), and the labels disagree.
    pub efference_copy: bool,
    /// Leave out the actions decided in a play mode where the player's commands cannot act
    /// (see [`player_can_act`]); cycles whose file records no play mode are kept.
    pub play_on_only: bool,
}

impl Default for DatasetOptions {
    /// Table 2 attributes only, no lag, play-on cycles only.
    fn default() -> Self {
        DatasetOptions {
            with_memory: false,
            lag_cycles: 0,
            play_on_only: true,
            efference_copy: true,
        }
    }
}

/// Whether the controlled player's commands act in `play_mode` (a server name), for a player
/// of side `side`. They act in `play_on` and `drop_ball`, and in the set plays its own side
/// takes (`kick_off`, `kick_in`, `free_kick`, `indirect_free_kick`, `corner_kick`,
/// `goal_kick`, `penalty_kick`, `penalty_ready` of its side: it may go to the ball and kick
/// it). They do not act (as rcssserver 19 and the embedded simulator run a step) in
/// `before_kick_off` (dashes are zeroed, and the kick-off places the players anyway),
/// `time_over` and `first_half_over` (nothing moves), the stopped modes after a goal
/// (`goal_l`, `goal_r`), an offside or a foul (kicks fail and the referee places the players
/// for the restart), `pause` / `human_judge`, and the other side's set plays (the referee
/// keeps the player 9.15 m from the ball until the other side puts it in play).
pub fn player_can_act(play_mode: &str, side: Side) -> bool {
    const OWN_SET_PLAYS: [&str; 8] = [
        "kick_off",
        "kick_in",
        "free_kick",
        "indirect_free_kick",
        "corner_kick",
        "goal_kick",
        "penalty_kick",
        "penalty_ready",
    ];
    match play_mode {
        "play_on" | "drop_ball" => true,
        _ => play_mode
            .strip_suffix(side.as_str())
            .and_then(|base| base.strip_suffix('_'))
            .is_some_and(|base| OWN_SET_PLAYS.contains(&base)),
    }
}

/// A percept's value by name, from its attributes or its memory attributes.
fn percept_value(percept: &Percept, name: &str) -> Option<f64> {
    percept
        .attributes
        .get(name)
        .or_else(|| percept.memory.get(name))
        .copied()
}

/// The agent's `BALL_MEMORY_TRUST_CYCLES`: a ball remembered longer ago than this is lost.
pub const BALL_MEMORY_TRUST_CYCLES: f64 = 10.0;
/// The agent's `VIEW_HALF_ANGLE_DEG`: a ball remembered inside the view cone but not seen is lost.
pub const VIEW_HALF_ANGLE_DEG: f64 = 45.0;
/// The agent's `FEEL_DIST_M`: a ball remembered this close but not seen is lost.
pub const FEEL_DIST_M: f64 = 3.0;
/// `Distance_Ball` of a lost ball in data sets (the agent's `LOST_BALL_DISTANCE_M`).
pub const LOST_BALL_DISTANCE_M: f64 = 200.0;
/// `Angle_Ball` of a lost ball in data sets (the agent's `LOST_BALL_ANGLE_DEG`).
pub const LOST_BALL_ANGLE_DEG: f64 = 180.0;

/// The relative angles an own turn moves the other way (Table 2 names).
const RELATIVE_ANGLES: [&str; 4] = [
    "Angle_Ball",
    "Angle_Opposite1",
    "Angle_Opposite2",
    "Angle_Opponent_goal",
];

/// Degrees counter-clockwise an action turns the player's view (the agent's `turn10` and
/// `turnminus10` turn exactly 10 degrees, up to the server's noise).
pub fn turn_of(label: ActionLabel) -> f64 {
    match label {
        ActionLabel::Turn10 => 10.0,
        ActionLabel::TurnMinus10 => -10.0,
        _ => 0.0,
    }
}

/// `name`'s value in `percept` (attributes, then memory) as the player knows it after
/// turning `turned_ccw_deg` since: `Angle` plus the turn, the [`RELATIVE_ANGLES`] minus it,
/// wrapped into (-180, 180] as the agent's angles are; anything else as recorded.
pub fn turned_value(percept: &Percept, name: &str, turned_ccw_deg: f64) -> Option<f64> {
    let v = percept_value(percept, name)?;
    if turned_ccw_deg == 0.0 {
        return Some(v);
    }
    let shift = if name == "Angle" {
        turned_ccw_deg
    } else if RELATIVE_ANGLES.contains(&name) {
        -turned_ccw_deg
    } else {
        return Some(v);
    };
    let mut a = (v + shift) % 360.0;
    if a > 180.0 {
        a -= 360.0;
    } else if a <= -180.0 {
        a += 360.0;
    }
    Some(a)
}

/// Whether the percept's player does not know where the ball is, as the agent's
/// `Attributes::ball_lost` says: `Valid_Ball = 0` and either `Mem_Ball_Age` is over
/// [`BALL_MEMORY_TRUST_CYCLES`] (999 = never seen) or the remembered ball is where the player
/// would see it (`|Angle_Ball| < 45` or `Distance_Ball <= 3`). Its `Distance_Ball` and
/// `Angle_Ball` are then [`LOST_BALL_DISTANCE_M`] and [`LOST_BALL_ANGLE_DEG`] in data sets.
/// A percept without `Valid_Ball` (an imported ARFF) is taken as it is.
pub fn ball_lost(percept: &Percept) -> bool {
    ball_lost_turned(percept, 0.0)
}

/// [`ball_lost`] of the percept as the player knows it after turning `turned_ccw_deg` since
/// ([`turned_value`]): a remembered ball the turns bring into the view cone is lost too.
pub fn ball_lost_turned(percept: &Percept, turned_ccw_deg: f64) -> bool {
    let value = |name| turned_value(percept, name, turned_ccw_deg);
    value("Valid_Ball") == Some(0.0)
        && (value("Mem_Ball_Age").is_some_and(|age| age > BALL_MEMORY_TRUST_CYCLES)
            || value("Angle_Ball").is_some_and(|a| a.abs() < VIEW_HALF_ANGLE_DEG)
            || value("Distance_Ball").is_some_and(|d| d <= FEEL_DIST_M))
}

/// One (attributes, action) instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// One value per attribute of the data set; `None` is ARFF's missing value `?`.
    pub values: Vec<Option<f64>>,
    /// The class.
    pub label: ActionLabel,
}

/// A data set: attribute names (the class `action` is implicit and last) and instances.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Attribute names in order, without the class.
    pub attributes: Vec<String>,
    /// The instances.
    pub instances: Vec<Instance>,
    /// The sessions the instances came from.
    pub sessions: Vec<SessionId>,
}

/// The output formats of a data set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DatasetFormat {
    /// Weka's ARFF.
    Arff,
    /// Comma-separated values with a header line; missing values are empty.
    Csv,
}

fn push_number(out: &mut String, value: Option<f64>, missing: &str) {
    match value {
        // f64's Display is the shortest text that reads back to the same number, never in
        // exponent form, which both Weka and CSV readers accept.
        Some(v) => {
            let _ = write!(out, "{v}");
        }
        None => out.push_str(missing),
    }
}

fn arff_name(name: &str) -> String {
    let plain = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
    if plain {
        name.to_string()
    } else {
        format!("'{}'", name.replace('\\', "\\\\").replace('\'', "\\'"))
    }
}

impl Dataset {
    /// The data set as ARFF text. With the Table 2 attributes only, the header is exactly the
    /// reference files' (`robosoccer_5370.arff`): relation `robosoccer_trace_<instances>`.
    pub fn to_arff(&self) -> String {
        let mut out = String::with_capacity(64 * (self.instances.len() + 20));
        let _ = write!(
            out,
            "@relation robosoccer_trace_{}\n\n",
            self.instances.len()
        );
        for name in &self.attributes {
            let _ = writeln!(out, "@attribute {} numeric", arff_name(name));
        }
        let classes: Vec<&str> = ActionLabel::CLASSES.iter().map(|c| c.as_str()).collect();
        let _ = write!(
            out,
            "@attribute action {{{}}}\n\n@data\n",
            classes.join(",")
        );
        for instance in &self.instances {
            for value in &instance.values {
                push_number(&mut out, *value, "?");
                out.push(',');
            }
            out.push_str(instance.label.as_str());
            out.push('\n');
        }
        out
    }

    /// The data set as CSV text with a header line.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(64 * (self.instances.len() + 2));
        for name in &self.attributes {
            out.push_str(name);
            out.push(',');
        }
        out.push_str("action\n");
        for instance in &self.instances {
            for value in &instance.values {
                push_number(&mut out, *value, "");
                out.push(',');
            }
            out.push_str(instance.label.as_str());
            out.push('\n');
        }
        out
    }

    /// The data set in `format`.
    pub fn render(&self, format: DatasetFormat) -> String {
        match format {
            DatasetFormat::Arff => self.to_arff(),
            DatasetFormat::Csv => self.to_csv(),
        }
    }

    /// A SHA-256 (hex) over the attribute names, the session ids and every instance: two data
    /// sets with the same fingerprint train the same rules.
    pub fn fingerprint(&self) -> String {
        let mut hasher = Sha256::new();
        for name in &self.attributes {
            hasher.update(name.as_bytes());
            hasher.update([0]);
        }
        for id in &self.sessions {
            hasher.update(id.0.to_le_bytes());
        }
        for instance in &self.instances {
            for value in &instance.values {
                match value {
                    Some(v) => hasher.update(v.to_bits().to_le_bytes()),
                    None => hasher.update([0xff; 8]),
                }
            }
            hasher.update(instance.label.as_str().as_bytes());
        }
        hasher
            .finalize()
            .iter()
            .fold(String::with_capacity(64), |mut s, b| {
                let _ = write!(s, "{b:02x}");
                s
            })
    }
}

impl Store {
    /// Builds the (attributes, action) instances of every complete or interrupted session the
    /// filter selects, in session then cycle order; cycles whose action is `none` are left out,
    /// and so are, as `options` says, actions in play modes where the player cannot act and
    /// actions without a percept `lag_cycles` earlier in their episode. A lost ball's
    /// `Distance_Ball` and `Angle_Ball` are far behind the player ([`ball_lost`]).
    /// A complete session's file must be whole; an interrupted one reads to its last chunk.
    pub async fn build_dataset(
        &self,
        filter: &SessionFilter,
        options: &DatasetOptions,
    ) -> Result<Dataset, StoreError> {
        self.build_dataset_with_progress(filter, options, &|_, _| {})
            .await
    }

    /// [`Store::build_dataset`], calling `progress(done, total)` as each session's file has
    /// been read (reading the files is most of the work).
    pub async fn build_dataset_with_progress(
        &self,
        filter: &SessionFilter,
        options: &DatasetOptions,
        progress: &(dyn Fn(usize, usize) + Send + Sync),
    ) -> Result<Dataset, StoreError> {
        let sessions: Vec<SessionRow> = self
            .sessions(filter)
            .await?
            .into_iter()
            .filter(|s| {
                matches!(
                    s.status,
                    SessionStatus::Complete | SessionStatus::Interrupted
                )
            })
            .collect();
        let mut recorded = Vec::new();
        progress(0, sessions.len());
        for (k, session) in sessions.iter().enumerate() {
            let read = read_cycles(&session.mcap_path, ReadMode::for_status(session.status))?;
            recorded.push(read);
            progress(k + 1, sessions.len());
        }
        let mut attributes: Vec<String> = TABLE2_ATTRIBUTES.iter().map(|s| s.to_string()).collect();
        let memory: Vec<String> = if options.with_memory {
            let names: BTreeSet<&String> = recorded
                .iter()
                .flatten()
                .flat_map(|c| c.percept.memory.keys())
                .collect();
            names.into_iter().cloned().collect()
        } else {
            Vec::new()
        };
        attributes.extend(memory.iter().cloned());
        let mut instances = Vec::new();
        for (session, cycles) in sessions.iter().zip(&recorded) {
            for (percept, turned, action) in paired(cycles, session.controlled.side, options) {
                let lost = ball_lost_turned(percept, turned);
                let mut values: Vec<Option<f64>> = TABLE2_ATTRIBUTES
                    .iter()
                    .map(|name| match *name {
                        "Distance_Ball" if lost => Some(LOST_BALL_DISTANCE_M),
                        "Angle_Ball" if lost => Some(LOST_BALL_ANGLE_DEG),
                        _ if percept.attributes.contains_key(*name) => {
                            turned_value(percept, name, turned)
                        }
                        _ => None,
                    })
                    .collect();
                values.extend(memory.iter().map(|name| percept.memory.get(name).copied()));
                instances.push(Instance {
                    values,
                    label: action.label,
                });
            }
        }
        Ok(Dataset {
            attributes,
            instances,
            sessions: sessions.iter().map(|s| s.id).collect(),
        })
    }

    /// Imports an ARFF data set as a session: one cycle per row, its numeric attributes in the
    /// percept (Table 2 names as attributes, any others as memory), its class as the action
    /// (no command text: it is not known). The whole file is checked before anything is
    /// written, so a bad file leaves the store unchanged.
    pub async fn import_arff(
        &self,
        path: &Path,
        meta: SessionMeta,
    ) -> Result<SessionRow, StoreError> {
        let text = std::fs::read_to_string(path).map_err(StoreError::io(path))?;
        let data = parse_arff(path, &text)?;
        if data.rows.is_empty() {
            return Err(StoreError::Arff {
                path: path.to_path_buf(),
                line: text.lines().count(),
                reason: "the data set has no instances: nothing to import".into(),
            });
        }
        let mut recorder = self.begin_session(meta).await?;
        for (row_index, row) in data.rows.iter().enumerate() {
            let cycle = u32::try_from(row_index).map_err(|_| StoreError::Arff {
                path: path.to_path_buf(),
                line: row.line,
                reason: "more rows than cycles a session can hold".into(),
            })?;
            let mut attributes = BTreeMap::new();
            let mut memory = BTreeMap::new();
            for (name, value) in data.attributes.iter().zip(&row.values) {
                if let Some(v) = value {
                    if TABLE2_ATTRIBUTES.contains(&name.as_str()) {
                        attributes.insert(name.clone(), *v);
                    } else {
                        memory.insert(name.clone(), *v);
                    }
                }
            }
            recorder.record_cycle(&CycleRecord {
                cycle,
                world: None,
                percept: Percept {
                    cycle,
                    messages: Vec::new(),
                    attributes,
                    memory,
                },
                action: Action {
                    cycle,
                    label: row.label.unwrap_or(ActionLabel::None),
                    command: String::new(),
                },
                rule: None,
                events: Vec::new(),
            })?;
        }
        recorder.finish(None).await
    }
}

/// The (percept, degrees turned since, action) triples of one session's recorded cycles (in
/// cycle order) that a data set keeps: actions other than `none`, decided where the player
/// can act when `play_on_only`, each with the percept `lag_cycles` before it in the same
/// episode and, with `efference_copy`, the degrees the player's own actions of the cycles in
/// between turned it ([`turn_of`]; 0 otherwise).
pub fn paired<'a>(
    cycles: &'a [RecordedCycle],
    side: Side,
    options: &DatasetOptions,
) -> impl Iterator<Item = (&'a Percept, f64, &'a Action)> + 'a {
    let lag = options.lag_cycles;
    let play_on_only = options.play_on_only;
    let efference_copy = options.efference_copy;
    cycles.iter().enumerate().filter_map(move |(i, c)| {
        if c.action.label == ActionLabel::None {
            return None;
        }
        if play_on_only
            && c.play_mode
                .as_deref()
                .is_some_and(|m| !player_can_act(m, side))
        {
            return None;
        }
        if lag == 0 {
            return Some((&c.percept, 0.0, &c.action));
        }
        let want = c.action.cycle.checked_sub(lag)?;
        let at = cycles[..i]
            .binary_search_by_key(&want, |p| p.percept.cycle)
            .ok()?;
        let earlier = cycles.get(at)?;
        if earlier.episode != c.episode {
            return None;
        }
        let turned = if efference_copy {
            cycles[at..i].iter().map(|p| turn_of(p.action.label)).sum()
        } else {
            0.0
        };
        Some((&earlier.percept, turned, &c.action))
    })
}

/// One data row of an ARFF file.
#[derive(Debug, Clone, PartialEq)]
pub struct ArffRow {
    /// Its 1-based line number.
    pub line: usize,
    /// One value per non-class attribute; `None` for `?`.
    pub values: Vec<Option<f64>>,
    /// The class; `None` for `?`.
    pub label: Option<ActionLabel>,
}

/// A parsed ARFF data set whose last attribute is the action class.
#[derive(Debug, Clone, PartialEq)]
pub struct ArffData {
    /// The relation name.
    pub relation: String,
    /// Non-class attribute names, in order.
    pub attributes: Vec<String>,
    /// The rows.
    pub rows: Vec<ArffRow>,
}

/// Splits off an ARFF name (plain or quoted) from the start of `text`.
fn split_name(text: &str) -> Option<(String, &str)> {
    let text = text.trim_start();
    let quote = text.chars().next()?;
    if quote == '\'' || quote == '"' {
        let mut name = String::new();
        let mut chars = text[1..].char_indices();
        while let Some((i, c)) = chars.next() {
            if c == '\\' {
                name.push(chars.next()?.1);
            } else if c == quote {
                return Some((name, &text[1 + i + 1..]));
            } else {
                name.push(c);
            }
        }
        None
    } else {
        let end = text
            .find(|c: char| c.is_whitespace() || c == '{')
            .unwrap_or(text.len());
        Some((text[..end].to_string(), &text[end..]))
    }
}

/// Parses ARFF text (`path` only names the file in errors). Every attribute but the last must
/// be numeric; the last must be nominal with action labels as values.
pub fn parse_arff(path: &Path, text: &str) -> Result<ArffData, StoreError> {
    let err = |line: usize, reason: String| StoreError::Arff {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut relation = None;
    let mut attributes: Vec<(String, usize)> = Vec::new();
    let mut class: Option<(String, Vec<ActionLabel>)> = None;
    let mut in_data = false;
    let mut rows = Vec::new();
    for (index, raw_line) in text.lines().enumerate() {
        let line_no = index + 1;
        let line = raw_line.trim();
        if line.is_empty() || line.starts_with('%') {
            continue;
        }
        if !in_data {
            let lower = line.to_ascii_lowercase();
            if lower.starts_with("@relation") {
                let (name, _) = split_name(&line["@relation".len()..])
                    .ok_or_else(|| err(line_no, "expected `@relation NAME`".into()))?;
                relation = Some(name);
            } else if lower.starts_with("@attribute") {
                if let Some((name, _)) = &class {
                    return Err(err(
                        line_no,
                        format!("attribute after the nominal class attribute `{name}`: the class must be last"),
                    ));
                }
                let (name, rest) = split_name(&line["@attribute".len()..])
                    .ok_or_else(|| err(line_no, "expected `@attribute NAME TYPE`".into()))?;
                let kind = rest.trim();
                let kind_lower = kind.to_ascii_lowercase();
                if matches!(kind_lower.as_str(), "numeric" | "real" | "integer") {
                    attributes.push((name, line_no));
                } else if let Some(inner) = kind.strip_prefix('{').and_then(|k| k.strip_suffix('}'))
                {
                    let mut labels = Vec::new();
                    for value in inner.split(',') {
                        let value = value.trim().trim_matches(|c| c == '\'' || c == '"');
                        labels.push(ActionLabel::parse(value).ok_or_else(|| {
                            err(
                                line_no,
                                format!(
                                    "class attribute `{name}`: value `{value}` is not an action \
                                     (kick60, kick99, dash60, dash99, turn10, turnminus10)"
                                ),
                            )
                        })?);
                    }
                    class = Some((name, labels));
                } else {
                    return Err(err(
                        line_no,
                        format!("attribute `{name}` has type `{kind}`, expected numeric (or a nominal class last)"),
                    ));
                }
            } else if lower.starts_with("@data") {
                if class.is_none() {
                    return Err(err(
                        line_no,
                        "no nominal class attribute declared before @data".into(),
                    ));
                }
                in_data = true;
            } else {
                return Err(err(
                    line_no,
                    format!("expected @relation, @attribute or @data, got `{line}`"),
                ));
            }
            continue;
        }
        let Some((class_name, labels)) = &class else {
            return Err(err(line_no, "data before @data".into()));
        };
        if line.starts_with('{') {
            return Err(err(line_no, "sparse ARFF rows are not supported".into()));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != attributes.len() + 1 {
            return Err(err(
                line_no,
                format!(
                    "expected {} values, got {}",
                    attributes.len() + 1,
                    fields.len()
                ),
            ));
        }
        let mut values = Vec::with_capacity(attributes.len());
        for ((name, _), field) in attributes.iter().zip(&fields) {
            if *field == "?" {
                values.push(None);
                continue;
            }
            match field.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(Some(v)),
                _ => {
                    return Err(err(
                        line_no,
                        format!("attribute `{name}` expects a number, got `{field}`"),
                    ))
                }
            }
        }
        let class_field = fields[attributes.len()].trim_matches(|c| c == '\'' || c == '"');
        let label = if class_field == "?" {
            None
        } else {
            match ActionLabel::parse(class_field) {
                Some(l) if labels.contains(&l) => Some(l),
                _ => {
                    return Err(err(
                        line_no,
                        format!(
                            "class attribute `{class_name}` expects one of its declared values, got `{class_field}`"
                        ),
                    ))
                }
            }
        };
        rows.push(ArffRow {
            line: line_no,
            values,
            label,
        });
    }
    if !in_data {
        return Err(err(text.lines().count().max(1), "no @data section".into()));
    }
    Ok(ArffData {
        relation: relation.unwrap_or_default(),
        attributes: attributes.into_iter().map(|(n, _)| n).collect(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reader::referee_play_mode;

    #[test]
    fn the_player_acts_in_play_on_and_its_own_sides_set_plays_only() {
        let acting = [
            "play_on",
            "drop_ball",
            "kick_off_l",
            "kick_in_l",
            "free_kick_l",
            "corner_kick_l",
            "goal_kick_l",
            "indirect_free_kick_l",
        ];
        let not_acting = [
            "before_kick_off",
            "time_over",
            "first_half_over",
            "goal_l",
            "goal_r",
            "kick_off_r",
            "free_kick_r",
            "corner_kick_r",
            "goal_kick_r",
            "offside_l",
            "foul_charge_l",
            "back_pass_l",
            "free_kick_fault_l",
            "pause",
            "",
            "kick_off",
        ];
        for m in acting {
            assert!(player_can_act(m, Side::Left), "{m}");
        }
        for m in not_acting {
            assert!(!player_can_act(m, Side::Left), "{m}");
        }
        assert!(player_can_act("kick_off_r", Side::Right));
        assert!(!player_can_act("kick_off_l", Side::Right));
    }

    #[test]
    fn referee_messages_name_their_play_modes() {
        let cases = [
            ("play_on", Some("play_on")),
            ("kick_off_r", Some("kick_off_r")),
            ("goal_l_3", Some("goal_l")),
            ("goal_r_12", Some("goal_r")),
            ("goal_kick_l", Some("goal_kick_l")),
            ("time_up", Some("time_over")),
            ("half_time", Some("first_half_over")),
            ("yellow_card_l_5", None),
            ("goal_l_", None),
            ("time_extended", None),
        ];
        for (text, mode) in cases {
            assert_eq!(referee_play_mode(text).as_deref(), mode, "{text}");
        }
    }
}
