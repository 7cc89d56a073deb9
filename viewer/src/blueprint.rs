//! The default layout sent with every recording: the field view on the left; the rule panel,
//! the action log, the plots and the state lanes (actions, episodes, flaws) on the right.

use crate::recording::{paths, TIMELINE};
use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, StateTimelineView, Tabs, TextDocumentView, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

/// The layout; the time panel shows the `cycle` timeline at 10 cycles per second (real time).
pub fn default_blueprint() -> Blueprint {
    let field = Spatial2DView::new("Field").with_origin("/").with_contents([
        "field/**".to_string(),
        "truth/**".to_string(),
        "agent/**".to_string(),
        "percept/**".to_string(),
    ]);
    let rule = TextDocumentView::new("Rule that fired").with_origin(paths::PANEL_RULE);
    let session = TextDocumentView::new("Session").with_origin(paths::PANEL_SESSION);
    let log = TextLogView::new("Actions and flaws").with_origin(paths::LOG);
    let ball = TimeSeriesView::new("Distance to ball (m)").with_origin("plots/ball_distance_m");
    let stamina = TimeSeriesView::new("Stamina").with_origin(paths::PLOT_STAMINA);
    let attributes = TimeSeriesView::new("Attributes").with_origin(paths::PLOT_ATTRIBUTES);
    let memory = TimeSeriesView::new("Memory").with_origin(paths::PLOT_MEMORY);
    let lanes = StateTimelineView::new("Actions, trials, flaws").with_origin("timeline");
    let right = Vertical::new([
        Tabs::new([rule.into(), session.into()]).into(),
        log.into(),
        Tabs::new([
            ball.into(),
            stamina.into(),
            attributes.into(),
            memory.into(),
        ])
        .into(),
        lanes.into(),
    ])
    .with_row_shares([1.2, 1.0, 1.2, 0.8]);
    Blueprint::new(Horizontal::new([field.into(), right.into()]).with_column_shares([1.6, 1.0]))
        .with_time_panel(TimePanel::new().with_timeline(TIMELINE).with_fps(10.0))
}
