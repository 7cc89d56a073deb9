//! Prints a [`Percept`] as the byte-exact `see` message of rcssserver 19 (protocols 13..19
//! share this grammar, reference §6.4): `(see T ((f c) 11.1 -57 0 0) ... ((l b) 58 -30))`.

use super::{
    Change, FlagName, Percept, PlayerIdentity, SeenAction, SeenBall, SeenFlag, SeenLine,
    SeenPlayer, Side,
};
use crate::quantize::{write_g6, write_int};

/// The team names as printed in `(p "NAME" ...)`: the real names, or the
/// `server::fixed_teamname_l/r` values when the caller wants the opponent's hidden.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TeamNames<'a> {
    /// Name of the left team.
    pub left: &'a str,
    /// Name of the right team.
    pub right: &'a str,
}

impl TeamNames<'_> {
    fn of(&self, side: Side) -> &str {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }
}

fn write_dist_dir(out: &mut String, dist_m: Option<f64>, dir_deg: i32) {
    if let Some(d) = dist_m {
        out.push(' ');
        write_g6(out, d);
    }
    out.push(' ');
    write_int(out, dir_deg);
}

fn write_change(out: &mut String, change: Option<Change>) {
    if let Some(c) = change {
        out.push(' ');
        write_g6(out, c.dist_chg_m);
        out.push(' ');
        write_g6(out, c.dir_chg_deg);
    }
}

fn write_flag(out: &mut String, flag: &SeenFlag) {
    out.push_str(" (");
    out.push_str(match flag.name {
        FlagName::Known(id) => id.landmark().name,
        FlagName::CloseFlag => "(F)",
        FlagName::CloseGoal => "(G)",
    });
    write_dist_dir(out, flag.dist_m, flag.dir_deg);
    write_change(out, flag.change);
    out.push(')');
}

fn write_ball(out: &mut String, ball: &SeenBall) {
    out.push_str(if ball.close { " ((B)" } else { " ((b)" });
    write_dist_dir(out, ball.dist_m, ball.dir_deg);
    write_change(out, ball.change);
    out.push(')');
}

fn write_player(out: &mut String, pl: &SeenPlayer, names: &TeamNames<'_>) {
    out.push_str(" (");
    match pl.identity {
        PlayerIdentity::Close => out.push_str("(P)"),
        PlayerIdentity::Unknown => out.push_str("(p)"),
        PlayerIdentity::Team(side) => {
            out.push_str("(p \"");
            out.push_str(names.of(side));
            out.push_str("\")");
        }
        PlayerIdentity::Full { side, unum, goalie } => {
            out.push_str("(p \"");
            out.push_str(names.of(side));
            out.push_str("\" ");
            write_int(out, i32::from(unum));
            if goalie {
                out.push_str(" goalie");
            }
            out.push(')');
        }
    }
    write_dist_dir(out, pl.dist_m, pl.dir_deg);
    write_change(out, pl.change);
    if let (Some(body), Some(head)) = (pl.body_dir_deg, pl.head_dir_deg) {
        out.push(' ');
        write_int(out, body);
        out.push(' ');
        write_int(out, head);
    }
    if let Some(point) = pl.point_dir_deg {
        out.push(' ');
        write_int(out, point);
    }
    match pl.action {
        SeenAction::None => {}
        SeenAction::Kicked => out.push_str(" k"),
        SeenAction::Tackling => out.push_str(" t"),
    }
    out.push(')');
}

fn write_line(out: &mut String, line: &SeenLine) {
    out.push_str(" (");
    out.push_str(line.line.name());
    write_dist_dir(out, line.dist_m, line.dir_deg);
    out.push(')');
}

/// Appends the `see` message for `percept` to `out` (without the NUL the server appends).
pub fn write_see(out: &mut String, percept: &Percept, names: &TeamNames<'_>) {
    out.push_str("(see ");
    write_int(out, percept.time);
    for flag in &percept.flags {
        write_flag(out, flag);
    }
    if let Some(ball) = &percept.ball {
        write_ball(out, ball);
    }
    for pl in &percept.players {
        write_player(out, pl, names);
    }
    for line in &percept.lines {
        write_line(out, line);
    }
    out.push(')');
}
