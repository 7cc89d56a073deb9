//! Turns a [`SessionView`] into rerun data on the `cycle` timeline: the scene is first built
//! into plain per-entity columns (one row per cycle), then each entity is sent with a single
//! `send_columns` call, which is what keeps a 6,000-cycle export well under a second.

use crate::geometry::{self, FieldPoint};
use crate::percept::{
    controlled_state, observer_pose, parse_percept, perceive, GhostMemory, ObjectClass,
    TeamResolver,
};
use crate::session::SessionView;
use crate::{ExportSummary, ViewOptions, ViewerError};
use rerun::{
    Arrows2D, Color, Ellipses2D, LineStrips2D, MediaType, Points2D, RecordingStream, Scalars,
    SeriesLines, StateChange, TextDocument, TextLog, TextLogLevel, TimeColumn,
};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use touchline_sim::ViewWidth as SimViewWidth;
use touchline_store::schema::{EpisodeEnd, Side, WorldState};

/// The timeline every per-cycle row is on.
pub const TIMELINE: &str = "cycle";

/// Entity paths, so that the blueprint and the tests name the same things.
pub mod paths {
    /// Pitch markings (static).
    pub const FIELD_LINES: &str = "field/lines";
    /// Both goals (static).
    pub const FIELD_GOALS: &str = "field/goals";
    /// True positions of every player, labelled with their numbers.
    pub const TRUTH_PLAYERS: &str = "truth/players";
    /// True position of the ball.
    pub const TRUTH_BALL: &str = "truth/ball";
    /// The controlled agent's vision cone.
    pub const AGENT_CONE: &str = "agent/view_cone";
    /// The controlled agent's body direction.
    pub const AGENT_BODY: &str = "agent/body_dir";
    /// The controlled agent's head direction.
    pub const AGENT_HEAD: &str = "agent/head_dir";
    /// Objects missing from the latest `see`, at their last seen position.
    pub const PERCEPT_GHOSTS: &str = "percept/ghosts";
    /// The rule panel: cycle, action, command and the full rule text.
    pub const PANEL_RULE: &str = "panel/rule";
    /// The session's description (static).
    pub const PANEL_SESSION: &str = "panel/session";
    /// One line per cycle: action and rule; flaw windows as warnings.
    pub const LOG: &str = "log/actions";
    /// True distance from the controlled agent to the ball.
    pub const PLOT_BALL_TRUE: &str = "plots/ball_distance_m/true";
    /// The `Distance_Ball` attribute the agent derived.
    pub const PLOT_BALL_PERCEIVED: &str = "plots/ball_distance_m/perceived";
    /// The controlled agent's stamina.
    pub const PLOT_STAMINA: &str = "plots/stamina";
    /// Prefix of one series per derived attribute.
    pub const PLOT_ATTRIBUTES: &str = "plots/attributes";
    /// Prefix of one series per memory attribute.
    pub const PLOT_MEMORY: &str = "plots/memory";
    /// The action of each cycle as a state lane.
    pub const TIMELINE_ACTION: &str = "timeline/action";
    /// The episodes (trials) as a state lane.
    pub const TIMELINE_EPISODE: &str = "timeline/episode";
    /// Prefix of one lane per flaw kind.
    pub const TIMELINE_FLAWS: &str = "timeline/flaws";

    /// The probability circles of one object class.
    pub fn percept(class: crate::percept::ObjectClass) -> String {
        format!("percept/{}", class.entity_name())
    }
}

/// An opaque colour (const, unlike `Color::from_rgb`).
const fn rgb(r: u8, g: u8, b: u8) -> Color {
    Color(rerun::datatypes::Rgba32::from_rgb(r, g, b))
}

/// A colour with unmultiplied alpha.
const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color {
    Color(rerun::datatypes::Rgba32::from_unmultiplied_rgba(r, g, b, a))
}

const WHITE: Color = rgb(235, 235, 235);
const GOAL_COLOUR: Color = rgb(250, 220, 90);
const LEFT_TEAM: Color = rgb(76, 139, 245);
const RIGHT_TEAM: Color = rgb(232, 69, 60);
const BALL_TRUE: Color = rgb(255, 255, 255);
const CONE: Color = rgba(255, 230, 120, 170);
const BODY: Color = rgb(255, 255, 255);
const HEAD: Color = rgb(255, 230, 120);

fn class_rgb(class: ObjectClass) -> (u8, u8, u8) {
    match class {
        ObjectClass::Ball => (255, 165, 0),
        ObjectClass::Opponent => (255, 79, 216),
        ObjectClass::Teammate => (55, 214, 122),
        ObjectClass::UnknownPlayer => (170, 170, 170),
    }
}

fn class_colour(class: ObjectClass, alpha: u8) -> Color {
    let (r, g, b) = class_rgb(class);
    rgba(r, g, b, alpha)
}

fn side_colour(side: Side) -> Color {
    match side {
        Side::Left => LEFT_TEAM,
        Side::Right => RIGHT_TEAM,
    }
}

fn p32(p: FieldPoint) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

/// Rows of one entity: a cycle and a batch length per row, the batches' items flattened.
#[derive(Debug)]
struct Rows<T> {
    cycles: Vec<i64>,
    lengths: Vec<usize>,
    items: Vec<T>,
}

impl<T> Default for Rows<T> {
    fn default() -> Self {
        Rows {
            cycles: Vec::new(),
            lengths: Vec::new(),
            items: Vec::new(),
        }
    }
}

impl<T> Rows<T> {
    fn push(&mut self, cycle: u32, items: impl IntoIterator<Item = T>) {
        let before = self.items.len();
        self.items.extend(items);
        self.cycles.push(i64::from(cycle));
        self.lengths.push(self.items.len() - before);
    }

    fn push_one(&mut self, cycle: u32, item: T) {
        self.push(cycle, std::iter::once(item));
    }

    fn time(&self) -> [TimeColumn; 1] {
        [TimeColumn::new_sequence(TIMELINE, self.cycles.clone())]
    }

    /// Keeps only the rows of cycles after `cycle` (rows need not be in cycle order).
    fn retain_after(&mut self, cycle: u32) {
        let after = i64::from(cycle);
        let mut items = std::mem::take(&mut self.items).into_iter();
        let mut kept = Rows::default();
        for (&row_cycle, &len) in self.cycles.iter().zip(&self.lengths) {
            let batch = items.by_ref().take(len);
            if row_cycle > after {
                let before = kept.items.len();
                kept.items.extend(batch);
                kept.cycles.push(row_cycle);
                kept.lengths.push(kept.items.len() - before);
            } else {
                batch.for_each(drop);
            }
        }
        *self = kept;
    }
}

#[derive(Debug, Clone)]
struct Point {
    pos: [f32; 2],
    colour: Color,
    radius_m: f32,
    label: String,
}

#[derive(Debug, Clone)]
struct Circle {
    centre: [f32; 2],
    radius_m: f32,
    colour: Color,
    label: String,
}

#[derive(Debug, Clone)]
struct Arrow {
    origin: [f32; 2],
    vector: [f32; 2],
    colour: Color,
    label: String,
}

/// Everything one export sends, built before anything is sent.
#[derive(Debug, Default)]
struct Scene {
    players: Rows<Point>,
    ball: Rows<Point>,
    cone: Rows<Vec<[f32; 2]>>,
    body: Rows<Arrow>,
    head: Rows<Arrow>,
    percepts: BTreeMap<ObjectClass, Rows<Circle>>,
    ghosts: Rows<Circle>,
    rule_panel: Rows<String>,
    log: Rows<(String, &'static str)>,
    ball_true: Rows<f64>,
    ball_perceived: Rows<f64>,
    stamina: Rows<f64>,
    attributes: BTreeMap<String, Rows<f64>>,
    memory: BTreeMap<String, Rows<f64>>,
    action_lane: Rows<String>,
    episode_lane: Rows<String>,
    flaw_lanes: BTreeMap<String, Rows<String>>,
}

impl Scene {
    fn retain_after(&mut self, cycle: u32) {
        self.players.retain_after(cycle);
        self.ball.retain_after(cycle);
        self.body.retain_after(cycle);
        self.head.retain_after(cycle);
        self.cone.retain_after(cycle);
        self.ghosts.retain_after(cycle);
        for rows in self.percepts.values_mut() {
            rows.retain_after(cycle);
        }
        self.log.retain_after(cycle);
        for rows in [&mut self.rule_panel, &mut self.action_lane] {
            rows.retain_after(cycle);
        }
        for rows in self.flaw_lanes.values_mut() {
            rows.retain_after(cycle);
        }
        for rows in [
            &mut self.ball_true,
            &mut self.ball_perceived,
            &mut self.stamina,
        ] {
            rows.retain_after(cycle);
        }
        for rows in self.attributes.values_mut().chain(self.memory.values_mut()) {
            rows.retain_after(cycle);
        }
    }
}

fn sim_width(width: touchline_protocol::ViewWidth) -> SimViewWidth {
    match width {
        touchline_protocol::ViewWidth::Narrow => SimViewWidth::Narrow,
        touchline_protocol::ViewWidth::Normal => SimViewWidth::Normal,
        touchline_protocol::ViewWidth::Wide => SimViewWidth::Wide,
    }
}

fn width_name(width: SimViewWidth) -> &'static str {
    touchline_sim::vision::view_width_name(width)
}

fn truth_rows(scene: &mut Scene, cycle: u32, world: &WorldState) {
    scene.players.push(
        cycle,
        world.players.iter().map(|p| Point {
            pos: [p.pos_m.x as f32, p.pos_m.y as f32],
            colour: side_colour(p.side),
            radius_m: geometry::PLAYER_RADIUS_M as f32,
            label: if p.goalie {
                format!("{}{} g", p.side.as_str(), p.unum)
            } else {
                format!("{}{}", p.side.as_str(), p.unum)
            },
        }),
    );
    scene.ball.push_one(
        cycle,
        Point {
            pos: [world.ball.pos_m.x as f32, world.ball.pos_m.y as f32],
            colour: BALL_TRUE,
            radius_m: 0.3,
            label: "ball".into(),
        },
    );
}

fn rule_panel_text(view: &SessionView, index: usize) -> String {
    let record = &view.cycles[index];
    let mut text = String::with_capacity(256);
    let _ = writeln!(
        text,
        "### Cycle {} — `{}`\n",
        record.cycle,
        record.action.label.as_str()
    );
    if !record.action.command.is_empty() {
        let _ = writeln!(text, "Command sent: `{}`\n", record.action.command);
    }
    match &record.rule {
        Some(rule) => {
            let _ = writeln!(
                text,
                "Rule {} of rule set v{} fired:\n\n```\n{}\n```",
                rule.rule_index, rule.rule_set_version, rule.rule_text
            );
        }
        None => text.push_str("No rule fired (not a rule-set agent).\n"),
    }
    for flaw in view
        .flaws
        .iter()
        .filter(|f| (f.first_cycle..=f.last_cycle).contains(&record.cycle))
    {
        let _ = writeln!(
            text,
            "\n**Flaw `{}`**, cycles {}–{}",
            flaw.kind, flaw.first_cycle, flaw.last_cycle
        );
    }
    text
}

fn build_scene(view: &SessionView, options: &ViewOptions) -> Scene {
    let mut scene = Scene::default();
    let controlled = view.metadata.controlled;
    let protocol_version = view.metadata.server.protocol_version;
    let mut teams = TeamResolver::new(options.own_team.clone());
    let mut memory = GhostMemory::default();
    let mut width = SimViewWidth::Normal;
    for (index, record) in view.cycles.iter().enumerate() {
        let cycle = record.cycle;
        let parsed = parse_percept(&record.percept);
        if let Some(body) = &parsed.sense_body {
            width = sim_width(body.view_width);
        }
        let world = record.world.as_ref();
        if let Some(world) = world {
            truth_rows(&mut scene, cycle, world);
            if let Some(me) = controlled_state(world, controlled) {
                let ball = [world.ball.pos_m.x, world.ball.pos_m.y];
                scene
                    .ball_true
                    .push_one(cycle, geometry::distance_m([me.pos_m.x, me.pos_m.y], ball));
                scene.stamina.push_one(cycle, me.stamina);
            }
        } else if let Some(body) = &parsed.sense_body {
            scene.stamina.push_one(cycle, body.stamina);
        }
        let pose = observer_pose(
            world,
            controlled,
            &record.percept,
            parsed.sense_body.as_ref(),
        );
        if let Some(pose) = &pose {
            let cone_deg = geometry::cone_width_deg(protocol_version, width);
            scene.cone.push(
                cycle,
                [
                    geometry::vision_cone(
                        pose.pos,
                        pose.head_dir_deg,
                        cone_deg,
                        options.cone_length_m,
                    ),
                    geometry::arc(pose.pos, options.visible_distance_m, 0.0, 360.0, 24),
                ]
                .map(|strip| strip.into_iter().map(p32).collect()),
            );
            let arrow = |dir_deg: f64, length_m: f64, colour: Color, label: String| Arrow {
                origin: p32(pose.pos),
                vector: p32(geometry::polar_to_field([0.0, 0.0], dir_deg, length_m, 0.0)),
                colour,
                label,
            };
            scene.body.push_one(
                cycle,
                arrow(
                    pose.body_dir_deg,
                    3.0,
                    BODY,
                    format!("body {:.0}°", pose.body_dir_deg),
                ),
            );
            scene.head.push_one(
                cycle,
                arrow(
                    pose.head_dir_deg,
                    6.0,
                    HEAD,
                    format!(
                        "head {:.0}° ({} {cone_deg:.0}°)",
                        pose.head_dir_deg,
                        width_name(width)
                    ),
                ),
            );
        }
        if let (Some(see), Some(pose)) = (&parsed.see, &pose) {
            let truth = world.map(|w| (w, controlled));
            let seen = perceive(see, pose, &mut teams, truth);
            for class in ObjectClass::ALL {
                scene.percepts.entry(class).or_default().push(
                    cycle,
                    seen.iter().filter(|o| o.class == class).map(|o| Circle {
                        centre: p32(o.pos),
                        radius_m: o.radius_m as f32,
                        colour: class_colour(class, 255),
                        label: format!("{} {:.1}m", o.label, o.dist_m),
                    }),
                );
            }
            memory.observe(cycle, &seen);
        }
        let fade = f64::from(options.ghost_fade_cycles.max(1));
        scene.ghosts.push(
            cycle,
            memory
                .ghosts(cycle, options.ghost_max_age_cycles)
                .into_iter()
                .map(|g| {
                    let left = (1.0 - f64::from(g.cycles_since) / fade).clamp(0.0, 1.0);
                    let alpha = (40.0 + 160.0 * left) as u8;
                    Circle {
                        centre: p32(g.pos),
                        radius_m: g.radius_m as f32,
                        colour: class_colour(g.class, alpha),
                        label: format!("{} −{}", g.label, g.cycles_since),
                    }
                }),
        );
        if let Some(d) = record.percept.attributes.get("Distance_Ball") {
            scene.ball_perceived.push_one(cycle, *d);
        }
        for (name, value) in &record.percept.attributes {
            scene
                .attributes
                .entry(name.clone())
                .or_default()
                .push_one(cycle, *value);
        }
        for (name, value) in &record.percept.memory {
            scene
                .memory
                .entry(name.clone())
                .or_default()
                .push_one(cycle, *value);
        }
        scene
            .rule_panel
            .push_one(cycle, rule_panel_text(view, index));
        let line = match &record.rule {
            Some(rule) => format!(
                "{} ← rule {}: {}",
                record.action.label.as_str(),
                rule.rule_index,
                rule.rule_text
            ),
            None => record.action.label.as_str().to_string(),
        };
        scene.log.push_one(cycle, (line, TextLogLevel::INFO));
        for (i, error) in &parsed.errors {
            scene.log.push_one(
                cycle,
                (
                    format!("message {i} did not parse: {error}"),
                    TextLogLevel::WARN,
                ),
            );
        }
        scene
            .action_lane
            .push_one(cycle, record.action.label.as_str().to_string());
    }
    scene
}

/// Episodes as a state lane.
fn annotate_episodes(episodes_ended: &[EpisodeEnd], scene: &mut Scene) {
    let mut episodes: Vec<(u32, String)> = Vec::new();
    for e in episodes_ended {
        episodes.push((
            e.first_cycle,
            format!("trial {} · {}", e.index, e.outcome.as_str()),
        ));
        episodes.push((e.last_cycle.saturating_add(1), String::new()));
    }
    push_lane(&mut scene.episode_lane, episodes);
}

/// Flaw windows as state lanes, and as warnings in the log.
fn annotate_flaws(view: &SessionView, scene: &mut Scene) {
    let mut by_kind: BTreeMap<&str, Vec<(u32, u32)>> = BTreeMap::new();
    for flaw in &view.flaws {
        by_kind
            .entry(flaw.kind.as_str())
            .or_default()
            .push((flaw.first_cycle, flaw.last_cycle));
    }
    for (kind, mut windows) in by_kind {
        windows.sort_unstable();
        // Overlapping windows of one kind are one range on its lane.
        let mut merged: Vec<(u32, u32)> = Vec::new();
        for (first, last) in windows {
            match merged.last_mut() {
                Some(prev) if first <= prev.1.saturating_add(1) => prev.1 = prev.1.max(last),
                _ => merged.push((first, last)),
            }
        }
        let changes = merged
            .into_iter()
            .flat_map(|(first, last)| {
                [
                    (first, kind.to_string()),
                    (last.saturating_add(1), String::new()),
                ]
            })
            .collect();
        push_lane(
            scene.flaw_lanes.entry(kind.to_string()).or_default(),
            changes,
        );
    }
    let mut warnings: Vec<(u32, String)> = view
        .flaws
        .iter()
        .map(|f| {
            let rules: Vec<String> = f
                .rules
                .iter()
                .map(|(rule, n)| format!("rule {rule} ×{n}"))
                .collect();
            (
                f.first_cycle,
                format!(
                    "flaw {} over cycles {}–{} ({} cycles); rules fired: {}",
                    f.kind,
                    f.first_cycle,
                    f.last_cycle,
                    f.last_cycle.saturating_sub(f.first_cycle) + 1,
                    if rules.is_empty() {
                        "none recorded".to_string()
                    } else {
                        rules.join(", ")
                    }
                ),
            )
        })
        .collect();
    warnings.sort();
    for (cycle, text) in warnings {
        scene.log.push_one(cycle, (text, TextLogLevel::WARN));
    }
}

/// State changes sorted by cycle; a reset and a new state at the same cycle keep the state.
fn push_lane(lane: &mut Rows<String>, mut changes: Vec<(u32, String)>) {
    changes.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then(a.1.is_empty().cmp(&b.1.is_empty()).reverse())
    });
    let mut last_cycle = None;
    for (cycle, state) in changes {
        if last_cycle == Some(cycle) {
            continue;
        }
        last_cycle = Some(cycle);
        lane.push_one(cycle, state);
    }
}

/// Wraps a rerun error with the entity it was about.
fn rr_err(path: &str) -> impl Fn(String) -> ViewerError + '_ {
    move |reason| ViewerError::Rerun {
        entity: path.to_string(),
        reason,
    }
}

/// Sends and counts one entity's rows.
struct Sender<'a> {
    rec: &'a RecordingStream,
    summary: &'a mut ExportSummary,
    /// Send the static layers and styling (once per stream).
    statics: bool,
}

impl Sender<'_> {
    fn columns(
        &mut self,
        path: &str,
        time: [TimeColumn; 1],
        rows: usize,
        columns: Result<
            impl IntoIterator<Item = rerun::SerializedComponentColumn>,
            rerun::SerializationError,
        >,
    ) -> Result<(), ViewerError> {
        if rows == 0 {
            return Ok(());
        }
        let columns = columns.map_err(|e| rr_err(path)(e.to_string()))?;
        self.rec
            .send_columns(path, time, columns)
            .map_err(|e| rr_err(path)(e.to_string()))?;
        *self.summary.rows.entry(path.to_string()).or_default() += rows;
        Ok(())
    }

    fn static_(
        &mut self,
        path: &str,
        archetype: &impl rerun::AsComponents,
    ) -> Result<(), ViewerError> {
        if !self.statics {
            return Ok(());
        }
        self.rec
            .log_static(path, archetype)
            .map_err(|e| rr_err(path)(e.to_string()))
    }

    /// `show_labels` false keeps the labels in the data (the selection panel shows them) but
    /// off the field view.
    fn points(
        &mut self,
        path: &str,
        rows: &Rows<Point>,
        show_labels: bool,
    ) -> Result<(), ViewerError> {
        let arch = Points2D::update_fields()
            .with_positions(rows.items.iter().map(|p| p.pos))
            .with_colors(rows.items.iter().map(|p| p.colour))
            .with_radii(rows.items.iter().map(|p| p.radius_m))
            .with_labels(rows.items.iter().map(|p| p.label.clone()));
        self.columns(
            path,
            rows.time(),
            rows.cycles.len(),
            arch.columns(rows.lengths.clone()),
        )?;
        self.static_(
            path,
            &Points2D::update_fields().with_show_labels(show_labels),
        )
    }

    fn circles(&mut self, path: &str, rows: &Rows<Circle>) -> Result<(), ViewerError> {
        let arch = Ellipses2D::update_fields()
            .with_centers(rows.items.iter().map(|c| c.centre))
            .with_half_sizes(rows.items.iter().map(|c| [c.radius_m, c.radius_m]))
            .with_colors(rows.items.iter().map(|c| c.colour))
            .with_labels(rows.items.iter().map(|c| c.label.clone()));
        self.columns(
            path,
            rows.time(),
            rows.cycles.len(),
            arch.columns(rows.lengths.clone()),
        )?;
        self.static_(
            path,
            &Ellipses2D::update_fields()
                .with_line_radii([0.12f32])
                .with_show_labels(true),
        )
    }

    fn arrows(&mut self, path: &str, rows: &Rows<Arrow>) -> Result<(), ViewerError> {
        let arch = Arrows2D::update_fields()
            .with_origins(rows.items.iter().map(|a| a.origin))
            .with_vectors(rows.items.iter().map(|a| a.vector))
            .with_colors(rows.items.iter().map(|a| a.colour))
            .with_labels(rows.items.iter().map(|a| a.label.clone()));
        self.columns(
            path,
            rows.time(),
            rows.cycles.len(),
            arch.columns(rows.lengths.clone()),
        )?;
        // The body and head arrows start at the player, where its number is drawn: their
        // labels (`head -120° (normal 90°)`) would sit on top of it, so they stay in the
        // selection panel only.
        self.static_(
            path,
            &Arrows2D::update_fields()
                .with_radii([0.15f32])
                .with_show_labels(false),
        )
    }

    fn scalars(&mut self, path: &str, name: &str, rows: &Rows<f64>) -> Result<(), ViewerError> {
        let arch = Scalars::update_fields().with_scalars(rows.items.iter().copied());
        self.columns(
            path,
            rows.time(),
            rows.cycles.len(),
            arch.columns(rows.lengths.clone()),
        )?;
        self.static_(path, &SeriesLines::new().with_names([name]))
    }

    fn lane(&mut self, path: &str, rows: &Rows<String>) -> Result<(), ViewerError> {
        let arch = StateChange::update_fields().with_state(rows.items.iter().cloned());
        self.columns(
            path,
            rows.time(),
            rows.cycles.len(),
            arch.columns(rows.lengths.clone()),
        )
    }
}

/// Which part of a session one send covers. Following a live session sends it in parts:
/// each part the cycles recorded since the previous one, and the flaw windows once, at the end
/// (the daemon stores them when the session ends).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Part {
    /// Send only the rows of cycles after this one (`None`: every cycle).
    pub after_cycle: Option<u32>,
    /// Episodes already sent: their lane rows are left out (an episode's range is only
    /// known once it ends, which may be after its first cycles were sent).
    pub episodes_sent: usize,
    /// Send the flaw lanes and warnings (all of them: a part never sends them twice).
    pub flaws: bool,
    /// Send the static layers (field, styling); the session panel goes with every part that
    /// sends statics or flaws, so it ends with the final counts.
    pub statics: bool,
}

impl Part {
    /// The whole session at once.
    pub const WHOLE: Part = Part {
        after_cycle: None,
        episodes_sent: 0,
        flaws: true,
        statics: true,
    };
}

/// Sends the whole session to `rec` (which already has its sink and blueprint).
pub fn send_session(
    rec: &RecordingStream,
    view: &SessionView,
    options: &ViewOptions,
) -> Result<ExportSummary, ViewerError> {
    send_part(rec, view, options, Part::WHOLE)
}

/// Sends one part of the session to `rec`. The scene is built from every cycle of `view`
/// (ghosts and team sides need the whole history) and then cut to the part.
pub fn send_part(
    rec: &RecordingStream,
    view: &SessionView,
    options: &ViewOptions,
    part: Part,
) -> Result<ExportSummary, ViewerError> {
    let mut scene = build_scene(view, options);
    if let Some(cycle) = part.after_cycle {
        scene.retain_after(cycle);
    }
    annotate_episodes(
        view.episodes.get(part.episodes_sent..).unwrap_or_default(),
        &mut scene,
    );
    if part.flaws {
        annotate_flaws(view, &mut scene);
    }
    let mut summary = ExportSummary {
        cycles: match part.after_cycle {
            None => view.cycles.len(),
            Some(after) => view.cycles.iter().filter(|c| c.cycle > after).count(),
        },
        rows: BTreeMap::new(),
    };
    let mut send = Sender {
        rec,
        summary: &mut summary,
        statics: part.statics || part.flaws,
    };
    let strips = |lines: Vec<Vec<FieldPoint>>| -> Vec<Vec<[f32; 2]>> {
        lines
            .into_iter()
            .map(|l| l.into_iter().map(p32).collect())
            .collect()
    };
    send.static_(
        paths::PANEL_SESSION,
        &TextDocument::new(session_text(view)).with_media_type(MediaType::markdown()),
    )?;
    send.statics = part.statics;
    send.static_(
        paths::FIELD_LINES,
        &LineStrips2D::new(strips(geometry::pitch_lines()))
            .with_colors([WHITE])
            .with_radii([0.12f32]),
    )?;
    send.static_(
        paths::FIELD_GOALS,
        &LineStrips2D::new(strips(geometry::goals().to_vec()))
            .with_colors([GOAL_COLOUR])
            .with_radii([0.25f32]),
    )?;
    send.points(paths::TRUTH_PLAYERS, &scene.players, true)?;
    // The ball is told by its colour; its label would cover the number of the player at it.
    send.points(paths::TRUTH_BALL, &scene.ball, false)?;
    let cone = LineStrips2D::update_fields()
        .with_strips(scene.cone.items.iter().cloned())
        .with_colors(std::iter::repeat_n(CONE, scene.cone.items.len()));
    send.columns(
        paths::AGENT_CONE,
        scene.cone.time(),
        scene.cone.cycles.len(),
        cone.columns(scene.cone.lengths.clone()),
    )?;
    send.static_(
        paths::AGENT_CONE,
        &LineStrips2D::update_fields().with_radii([0.1f32]),
    )?;
    send.arrows(paths::AGENT_BODY, &scene.body)?;
    send.arrows(paths::AGENT_HEAD, &scene.head)?;
    for (class, rows) in &scene.percepts {
        send.circles(&paths::percept(*class), rows)?;
    }
    send.circles(paths::PERCEPT_GHOSTS, &scene.ghosts)?;
    let panel =
        TextDocument::update_fields().with_many_text(scene.rule_panel.items.iter().cloned());
    send.columns(
        paths::PANEL_RULE,
        scene.rule_panel.time(),
        scene.rule_panel.cycles.len(),
        panel.columns(scene.rule_panel.lengths.clone()),
    )?;
    send.static_(
        paths::PANEL_RULE,
        &TextDocument::update_fields().with_media_type(MediaType::markdown()),
    )?;
    let log = TextLog::update_fields()
        .with_many_text(scene.log.items.iter().map(|(t, _)| t.clone()))
        .with_many_level(scene.log.items.iter().map(|(_, l)| *l));
    // The log's rows are appended out of cycle order (flaw warnings last); rerun sorts them.
    send.columns(
        paths::LOG,
        scene.log.time(),
        scene.log.cycles.len(),
        log.columns(scene.log.lengths.clone()),
    )?;
    send.scalars(
        paths::PLOT_BALL_TRUE,
        "true distance to ball (m)",
        &scene.ball_true,
    )?;
    send.scalars(
        paths::PLOT_BALL_PERCEIVED,
        "Distance_Ball (perceived)",
        &scene.ball_perceived,
    )?;
    send.scalars(paths::PLOT_STAMINA, "stamina", &scene.stamina)?;
    for (name, rows) in &scene.attributes {
        send.scalars(&format!("{}/{name}", paths::PLOT_ATTRIBUTES), name, rows)?;
    }
    for (name, rows) in &scene.memory {
        send.scalars(&format!("{}/{name}", paths::PLOT_MEMORY), name, rows)?;
    }
    send.lane(paths::TIMELINE_ACTION, &scene.action_lane)?;
    send.lane(paths::TIMELINE_EPISODE, &scene.episode_lane)?;
    for (kind, rows) in &scene.flaw_lanes {
        send.lane(&format!("{}/{kind}", paths::TIMELINE_FLAWS), rows)?;
    }
    Ok(summary)
}

fn session_text(view: &SessionView) -> String {
    let m = &view.metadata;
    let mut text = format!(
        "## Session {}\n\n* kind: {}\n* scenario: {}\n* seed: {}\n* policy: {}\n* rule set: {}\n\
         * server: {} (protocol {})\n* controlled player: {} {}\n* cycles: {}\n* episodes: {}\n\
         * flaw windows: {}\n",
        m.session_id,
        m.kind.as_str(),
        m.scenario,
        m.seed,
        m.policy.as_deref().unwrap_or("-"),
        m.rule_set_version
            .map_or("-".to_string(), |v| format!("v{v}")),
        m.server.mode.as_str(),
        m.server.protocol_version,
        m.controlled.side.as_str(),
        m.controlled.unum,
        view.cycles.len(),
        view.episodes.len(),
        view.flaws.len(),
    );
    if let Some(reason) = &view.stopped_early {
        let _ = writeln!(
            text,
            "\n**The file is torn**: read stopped early ({reason})."
        );
    }
    text
}
