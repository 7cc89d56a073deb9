//! proptest strategies for every message and command the codec can represent.

use proptest::prelude::*;
use touchline_protocol::*;

/// Any finite `f64`, plus the short decimals servers actually print.
pub fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        (-100_000i64..100_000, 0u32..4).prop_map(|(m, e)| m as f64 / 10f64.powi(e as i32)),
    ]
}

pub fn side() -> impl Strategy<Value = Side> {
    prop_oneof![Just(Side::Left), Just(Side::Right)]
}

pub fn unum() -> impl Strategy<Value = Unum> {
    (1u32..=11).prop_map(|n| Unum::new(n).unwrap())
}

pub fn team() -> impl Strategy<Value = TeamName> {
    "[-+_a-zA-Z0-9]{1,15}".prop_map(|s| TeamName::new(&s).unwrap())
}

pub fn say_text() -> impl Strategy<Value = SayText> {
    "[ !#-~]{0,20}".prop_map(|s| SayText::new(&s).unwrap())
}

/// One bare word for say commands (they may be unquoted on the wire but we write quotes).
pub fn play_mode() -> impl Strategy<Value = PlayMode> {
    (0..PlayMode::ALL.len()).prop_map(|i| PlayMode::ALL[i])
}

pub fn version() -> impl Strategy<Value = ProtocolVersion> {
    prop_oneof![
        Just(ProtocolVersion::V15),
        Just(ProtocolVersion::V19),
        num().prop_map(ProtocolVersion)
    ]
}

fn width() -> impl Strategy<Value = ViewWidth> {
    prop_oneof![
        Just(ViewWidth::Narrow),
        Just(ViewWidth::Normal),
        Just(ViewWidth::Wide)
    ]
}

fn quality() -> impl Strategy<Value = ViewQuality> {
    prop_oneof![Just(ViewQuality::High), Just(ViewQuality::Low)]
}

fn card() -> impl Strategy<Value = Card> {
    prop_oneof![Just(Card::Yellow), Just(Card::Red)]
}

fn action() -> impl Strategy<Value = SeenAction> {
    prop_oneof![
        Just(SeenAction::Tackle),
        Just(SeenAction::Kick),
        Just(SeenAction::Foul)
    ]
}

pub fn player_command() -> impl Strategy<Value = PlayerCommand> {
    let attention_team = prop_oneof![
        Just(AttentionTeam::Our),
        Just(AttentionTeam::Opp),
        Just(AttentionTeam::Left),
        Just(AttentionTeam::Right),
        team()
            .prop_filter("not a keyword", |t| ![
                "our", "opp", "l", "r", "left", "right", "off", "on", "partial", "complete"
            ]
            .contains(&t.as_str()))
            .prop_map(AttentionTeam::Named),
    ];
    prop_oneof![
        (team(), proptest::option::of(version()), any::<bool>()).prop_map(
            |(team, version, goalie)| PlayerCommand::Init(PlayerInit {
                team,
                version,
                goalie
            })
        ),
        (team(), unum()).prop_map(|(team, unum)| PlayerCommand::Reconnect { team, unum }),
        Just(PlayerCommand::Bye),
        (num(), proptest::option::of(num()))
            .prop_map(|(power, dir_deg)| PlayerCommand::Dash { power, dir_deg }),
        num().prop_map(|moment_deg| PlayerCommand::Turn { moment_deg }),
        num().prop_map(|angle_deg| PlayerCommand::TurnNeck { angle_deg }),
        (num(), num()).prop_map(|(power, dir_deg)| PlayerCommand::Kick { power, dir_deg }),
        num().prop_map(|dir_deg| PlayerCommand::Catch { dir_deg }),
        (num(), num()).prop_map(|(x_m, y_m)| PlayerCommand::Move { x_m, y_m }),
        (num(), proptest::option::of(any::<bool>()))
            .prop_map(|(dir_deg, foul)| PlayerCommand::Tackle { dir_deg, foul }),
        (width(), proptest::option::of(quality()))
            .prop_map(|(width, quality)| PlayerCommand::ChangeView { width, quality }),
        (num(), num()).prop_map(|(dist_m, dir_deg)| PlayerCommand::ChangeFocus { dist_m, dir_deg }),
        say_text().prop_map(PlayerCommand::Say),
        prop_oneof![
            Just(PointTo::Off),
            (num(), num()).prop_map(|(dist_m, dir_deg)| PointTo::At { dist_m, dir_deg })
        ]
        .prop_map(PlayerCommand::PointTo),
        proptest::option::of((attention_team.clone(), any::<i32>()))
            .prop_map(PlayerCommand::AttentionTo),
        (
            any::<bool>(),
            proptest::option::of(attention_team),
            proptest::option::of(any::<bool>())
        )
            .prop_map(|(on, team, complete)| PlayerCommand::Ear { on, team, complete }),
        Just(PlayerCommand::SenseBody),
        Just(PlayerCommand::Score),
        Just(PlayerCommand::SynchSee),
        Just(PlayerCommand::GaussianSee),
        Just(PlayerCommand::Done),
        any::<u32>().prop_map(PlayerCommand::Compression),
        (any::<u32>(), any::<u32>())
            .prop_map(|(min_ver, max_ver)| PlayerCommand::Clang { min_ver, max_ver }),
    ]
}

pub fn trainer_command() -> impl Strategy<Value = TrainerCommand> {
    let target = prop_oneof![
        Just(MoveTarget::Ball),
        (team(), unum()).prop_map(|(team, unum)| MoveTarget::Player { team, unum })
    ];
    let extra = prop_oneof![
        Just(MoveExtra::None),
        num().prop_map(|dir_deg| MoveExtra::Dir { dir_deg }),
        (num(), num(), num()).prop_map(|(dir_deg, vx_m_per_cycle, vy_m_per_cycle)| {
            MoveExtra::DirVel {
                dir_deg,
                vx_m_per_cycle,
                vy_m_per_cycle,
            }
        }),
    ];
    prop_oneof![
        proptest::option::of(version()).prop_map(|version| TrainerCommand::Init { version }),
        (target, num(), num(), extra).prop_map(|(target, x_m, y_m, extra)| TrainerCommand::Move(
            TrainerMove {
                target,
                x_m,
                y_m,
                extra
            }
        )),
        play_mode().prop_map(TrainerCommand::ChangeMode),
        Just(TrainerCommand::Start),
        Just(TrainerCommand::Recover),
        Just(TrainerCommand::Look),
        any::<bool>().prop_map(TrainerCommand::Eye),
        any::<bool>().prop_map(TrainerCommand::Ear),
        Just(TrainerCommand::CheckBall),
        Just(TrainerCommand::TeamNames),
        say_text().prop_map(TrainerCommand::Say),
        (team(), unum(), any::<u32>()).prop_map(|(team, unum, t)| {
            TrainerCommand::ChangePlayerType {
                team,
                unum,
                player_type: PlayerTypeId(t),
            }
        }),
        Just(TrainerCommand::Done),
        Just(TrainerCommand::Bye),
    ]
}

/// Values in one of the layouts the server writes (see [`SeenValues`]).
pub fn seen_values() -> impl Strategy<Value = SeenValues> {
    (
        0usize..7,
        [num(), num(), num(), num(), num(), num(), num()],
        proptest::option::of(action()),
        proptest::option::of(card()),
    )
        .prop_map(|(layout, n, action, card)| {
            let mut v = if layout == 0 {
                SeenValues::dir_only(n[1])
            } else {
                SeenValues::at(n[0], n[1])
            };
            let change = Some(SeenChange {
                dist_chg_m: n[2],
                dir_chg_deg: n[3],
            });
            let facing = Some(SeenFacing {
                body_dir_deg: n[4],
                head_dir_deg: n[5],
            });
            match layout {
                2 => v.point_dir_deg = Some(n[6]),
                3 => v.change = change,
                4 => {
                    v.change = change;
                    v.point_dir_deg = Some(n[6]);
                }
                5 => {
                    v.change = change;
                    v.facing = facing;
                }
                6 => {
                    v.change = change;
                    v.facing = facing;
                    v.point_dir_deg = Some(n[6]);
                }
                _ => {}
            }
            v.action = action;
            v.card = card;
            v
        })
}

pub fn object_name() -> impl Strategy<Value = ObjectName> {
    let player = (proptest::option::of((team(), proptest::option::of((unum(), any::<bool>())))))
        .prop_map(|t| match t {
            None => SeenPlayer {
                team: None,
                unum: None,
                goalie: false,
            },
            Some((team, None)) => SeenPlayer {
                team: Some(team),
                unum: None,
                goalie: false,
            },
            Some((team, Some((unum, goalie)))) => SeenPlayer {
                team: Some(team),
                unum: Some(unum),
                goalie,
            },
        });
    prop_oneof![
        (0..LANDMARK_COUNT).prop_map(|i| ObjectName::Landmark(Landmark::from_index(i).unwrap())),
        Just(ObjectName::Ball),
        player.prop_map(ObjectName::Player),
        (0usize..4).prop_map(|i| ObjectName::Line(Line::ALL[i])),
        Just(ObjectName::CloseFlag),
        Just(ObjectName::CloseGoal),
        Just(ObjectName::CloseBall),
        Just(ObjectName::ClosePlayer),
    ]
}

pub fn see() -> impl Strategy<Value = See> {
    (
        any::<u32>(),
        proptest::collection::vec((object_name(), seen_values()), 0..30),
    )
        .prop_map(|(cycle, objs)| See {
            cycle,
            objects: objs
                .into_iter()
                .map(|(name, values)| SeenObject { name, values })
                .collect(),
        })
}

pub fn sense_body() -> impl Strategy<Value = SenseBody> {
    (
        (
            any::<u32>(),
            width(),
            quality(),
            num(),
            num(),
            proptest::option::of(num()),
            num(),
            num(),
            num(),
        ),
        (any::<[u32; 8]>(), proptest::option::of(any::<u32>())),
        (any::<u32>(), any::<u32>(), num(), num(), any::<u32>()),
        (
            proptest::option::of((side(), unum())),
            any::<u32>(),
            any::<u32>(),
            any::<u32>(),
        ),
        (
            any::<[bool; 3]>(),
            any::<u32>(),
            proptest::option::of(card()),
            proptest::option::of((num(), num())),
        ),
    )
        .prop_map(|(a, b, c, d, e)| SenseBody {
            cycle: a.0,
            view_width: a.1,
            view_quality: a.2,
            stamina: a.3,
            effort: a.4,
            stamina_capacity: a.5,
            speed_m_per_cycle: a.6,
            speed_dir_deg: a.7,
            head_angle_deg: a.8,
            counts: CommandCounts {
                kick: b.0[0],
                dash: b.0[1],
                turn: b.0[2],
                say: b.0[3],
                turn_neck: b.0[4],
                catch: b.0[5],
                moves: b.0[6],
                change_view: b.0[7],
                change_focus: b.1,
            },
            arm: ArmState {
                movable_cycles: c.0,
                expires_cycles: c.1,
                target_dist_m: c.2,
                target_dir_deg: c.3,
                count: c.4,
            },
            focus: AttentionState {
                target: d.0,
                count: d.1,
            },
            tackle: TackleState {
                expires_cycles: d.2,
                count: d.3,
            },
            collision: Collisions {
                ball: e.0[0],
                player: e.0[1],
                post: e.0[2],
            },
            foul: FoulState {
                charged_cycles: e.1,
                card: e.2,
            },
            focus_point: e.3.map(|(dist_m, dir_deg)| FocusPoint { dist_m, dir_deg }),
        })
}

fn referee_message() -> impl Strategy<Value = RefereeMessage> {
    prop_oneof![
        play_mode().prop_map(RefereeMessage::PlayMode),
        (side(), any::<u32>()).prop_map(|(side, score)| RefereeMessage::Goal { side, score }),
        (side(), unum(), card()).prop_map(|(side, unum, card)| RefereeMessage::Card {
            side,
            unum,
            card
        }),
        side().prop_map(RefereeMessage::GoalieCatchBall),
        side().prop_map(RefereeMessage::Foul),
        Just(RefereeMessage::HalfTime),
        Just(RefereeMessage::TimeUp),
        Just(RefereeMessage::TimeUpWithoutATeam),
        Just(RefereeMessage::TimeExtended),
    ]
}

/// A coach-language style expression kept verbatim.
fn raw_expr() -> impl Strategy<Value = String> {
    ("[a-z]{1,8}", say_text()).prop_map(|(w, t)| format!("({w} \"{t}\")"))
}

pub fn hear() -> impl Strategy<Value = Hear> {
    let speaker = prop_oneof![
        Just(Speaker::Referee),
        Just(Speaker::Myself),
        side().prop_map(Speaker::OnlineCoach),
        (proptest::option::of(num()), unum())
            .prop_map(|(dir_deg, unum)| Speaker::Teammate { dir_deg, unum }),
        proptest::option::of(num()).prop_map(|dir_deg| Speaker::Opponent { dir_deg }),
        num().prop_map(|dir_deg| Speaker::Direction { dir_deg }),
        (team(), unum()).prop_map(|(t, u)| Speaker::Other(format!("(p \"{t}\" {u})"))),
        "[a-z][a-z_]{0,10}"
            .prop_filter("not a keyword", |w| ![
                "referee",
                "self",
                "our",
                "opp",
                "online_coach_left",
                "online_coach_right"
            ]
            .contains(&w.as_str()))
            .prop_map(Speaker::Other),
    ];
    let content = prop_oneof![
        say_text().prop_map(Heard::Text),
        raw_expr().prop_map(Heard::Raw),
        Just(Heard::Nothing),
    ];
    prop_oneof![
        (any::<u32>(), referee_message(), any::<bool>()).prop_map(|(cycle, m, sender_first)| {
            Hear {
                cycle,
                sender: Speaker::Referee,
                message: Heard::Referee(m),
                layout: if sender_first {
                    HearLayout::SenderFirst
                } else {
                    HearLayout::TimeFirst
                },
            }
        }),
        (any::<u32>(), speaker, content).prop_map(|(cycle, sender, message)| Hear {
            cycle,
            sender,
            message,
            layout: HearLayout::TimeFirst
        }),
    ]
}

pub fn global_view() -> impl Strategy<Value = GlobalView> {
    let player = (
        (team(), unum(), any::<bool>()),
        [num(), num(), num(), num(), num(), num()],
        (
            proptest::option::of(num()),
            proptest::option::of(action()),
            proptest::option::of(card()),
        ),
    )
        .prop_map(|(id, n, extra)| {
            GlobalObject::Player(GlobalPlayer {
                team: id.0,
                unum: id.1,
                goalie: id.2,
                x_m: n[0],
                y_m: n[1],
                vx_m_per_cycle: n[2],
                vy_m_per_cycle: n[3],
                body_dir_deg: n[4],
                neck_deg: n[5],
                point_dir_deg: extra.0,
                action: extra.1,
                card: extra.2,
            })
        });
    let object = prop_oneof![
        (side(), num(), num()).prop_map(|(side, x_m, y_m)| GlobalObject::Goal { side, x_m, y_m }),
        (num(), num(), num(), num()).prop_map(|(x_m, y_m, vx_m_per_cycle, vy_m_per_cycle)| {
            GlobalObject::Ball {
                x_m,
                y_m,
                vx_m_per_cycle,
                vy_m_per_cycle,
            }
        }),
        player,
    ];
    (any::<u32>(), proptest::collection::vec(object, 0..8))
        .prop_map(|(cycle, objects)| GlobalView { cycle, objects })
}

fn full_state_player() -> impl Strategy<Value = FullStatePlayer> {
    (
        (side(), unum(), any::<bool>(), any::<u32>()),
        [num(), num(), num(), num(), num(), num()],
        (
            proptest::option::of((num(), num())),
            proptest::option::of((num(), num())),
        ),
        [num(), num(), num(), num()],
        (proptest::option::of(action()), proptest::option::of(card())),
    )
        .prop_map(|(id, n, (arm, focus), s, (action, card))| FullStatePlayer {
            side: id.0,
            unum: id.1,
            goalie: id.2,
            player_type: PlayerTypeId(id.3),
            x_m: n[0],
            y_m: n[1],
            vx_m_per_cycle: n[2],
            vy_m_per_cycle: n[3],
            body_dir_deg: n[4],
            neck_deg: n[5],
            pointing: arm.map(|(dist_m, dir_rad)| ArmPointing { dist_m, dir_rad }),
            focus_point: focus.map(|(dist_m, dir_deg)| FocusPoint { dist_m, dir_deg }),
            stamina: s[0],
            effort: s[1],
            recovery: s[2],
            stamina_capacity: s[3],
            action,
            card,
        })
}

pub fn full_state() -> impl Strategy<Value = FullState> {
    let mode = prop_oneof![
        play_mode().prop_map(FullStatePlayMode::Mode),
        side().prop_map(FullStatePlayMode::GoalieCatchBall),
    ];
    (
        (any::<u32>(), mode, quality(), width()),
        (any::<[u32; 8]>(), proptest::option::of(any::<u32>())),
        (any::<u32>(), any::<u32>(), num(), num(), any::<u32>()),
        (any::<u32>(), any::<u32>(), [num(), num(), num(), num()]),
        proptest::collection::vec(full_state_player(), 0..23),
    )
        .prop_map(|(a, b, c, d, players)| FullState {
            cycle: a.0,
            play_mode: a.1,
            view_quality: a.2,
            view_width: a.3,
            counts: CommandCounts {
                kick: b.0[0],
                dash: b.0[1],
                turn: b.0[2],
                say: b.0[3],
                turn_neck: b.0[4],
                catch: b.0[5],
                moves: b.0[6],
                change_view: b.0[7],
                change_focus: b.1,
            },
            arm: ArmState {
                movable_cycles: c.0,
                expires_cycles: c.1,
                target_dist_m: c.2,
                target_dir_deg: c.3,
                count: c.4,
            },
            our_score: d.0,
            opp_score: d.1,
            ball: FullStateBall {
                x_m: d.2[0],
                y_m: d.2[1],
                vx_m_per_cycle: d.2[2],
                vy_m_per_cycle: d.2[3],
            },
            players,
        })
}

fn ok_reply() -> impl Strategy<Value = OkReply> {
    let location = prop_oneof![
        Just(BallLocation::InField),
        Just(BallLocation::GoalLeft),
        Just(BallLocation::GoalRight),
        Just(BallLocation::OutOfField)
    ];
    prop_oneof![
        Just(OkReply::SynchSee),
        Just(OkReply::ChangeMode),
        Just(OkReply::Move),
        Just(OkReply::Start),
        Just(OkReply::Recover),
        Just(OkReply::Say),
        Just(OkReply::GaussianSee),
        any::<bool>().prop_map(OkReply::Eye),
        any::<bool>().prop_map(OkReply::Ear),
        (any::<u32>(), location)
            .prop_map(|(cycle, location)| OkReply::CheckBall { cycle, location }),
        global_view().prop_map(OkReply::Look),
        (proptest::option::of(team()), proptest::option::of(team()))
            .prop_map(|(left, right)| OkReply::TeamNames { left, right }),
        (1u32..20, 1u32..20).prop_map(|(a, b)| OkReply::Other(format!("clang (ver {a} {b})"))),
    ]
}

/// Params: rcssserver defaults with a few fields changed and unknown extras appended.
fn unknown_params() -> impl Strategy<Value = ParamList> {
    proptest::collection::vec(
        (
            "x_[a-z_]{1,10}",
            prop_oneof![
                num().prop_map(ParamValue::Number),
                "[ !#-~]{0,12}".prop_map(ParamValue::Text)
            ],
        ),
        0..4,
    )
    .prop_map(ParamList)
}

fn server_params() -> impl Strategy<Value = ServerParams> {
    (
        num(),
        -1_000_000_000_000i64..1_000_000_000_000,
        any::<bool>(),
        "[ !#-~]{0,12}",
        unknown_params(),
    )
        .prop_map(|(x, i, b, s, unknown)| ServerParams {
            ball_decay: x,
            half_time_s: i,
            synch_mode: b,
            game_log_dir: s,
            unknown,
            ..ServerParams::default()
        })
}

fn player_params() -> impl Strategy<Value = PlayerParams> {
    (num(), any::<i32>(), any::<bool>(), unknown_params()).prop_map(|(x, i, b, unknown)| {
        PlayerParams {
            player_decay_delta_max: x,
            random_seed: i64::from(i),
            allow_mult_default_type: b,
            unknown,
            ..PlayerParams::default()
        }
    })
}

fn player_type() -> impl Strategy<Value = PlayerType> {
    (0i64..18, num(), num(), unknown_params()).prop_map(|(id, a, b, unknown)| PlayerType {
        id,
        player_speed_max_m_per_cycle: a,
        kickable_margin_m: b,
        unknown,
        ..PlayerType::default()
    })
}

pub fn server_message() -> impl Strategy<Value = ServerMessage> {
    let error = prop_oneof![
        (0..ServerError::KNOWN.len()).prop_map(|i| ServerError::KNOWN[i].clone()),
        team().prop_map(|t| ServerError::Other(format!("no team with name {t}"))),
    ];
    let warning = (0..ServerWarning::KNOWN.len()).prop_map(|i| ServerWarning::KNOWN[i].clone());
    prop_oneof![
        (side(), unum(), play_mode()).prop_map(|(side, unum, play_mode)| ServerMessage::Init {
            side,
            unum,
            play_mode
        }),
        Just(ServerMessage::InitOk),
        side().prop_map(|side| ServerMessage::InitCoach { side }),
        (side(), play_mode())
            .prop_map(|(side, play_mode)| ServerMessage::Reconnect { side, play_mode }),
        error.prop_map(ServerMessage::Error),
        warning.prop_map(ServerMessage::Warning),
        ok_reply().prop_map(ServerMessage::Ok),
        server_params().prop_map(|p| ServerMessage::ServerParam(Box::new(p))),
        player_params().prop_map(|p| ServerMessage::PlayerParam(Box::new(p))),
        player_type().prop_map(|p| ServerMessage::PlayerType(Box::new(p))),
        see().prop_map(ServerMessage::See),
        global_view().prop_map(ServerMessage::SeeGlobal),
        sense_body().prop_map(|s| ServerMessage::SenseBody(Box::new(s))),
        hear().prop_map(ServerMessage::Hear),
        full_state().prop_map(|s| ServerMessage::FullState(Box::new(s))),
        Just(ServerMessage::Think),
        (
            unum(),
            proptest::option::of(any::<u32>().prop_map(PlayerTypeId))
        )
            .prop_map(|(unum, player_type)| ServerMessage::ChangePlayerType { unum, player_type }),
        (any::<u32>(), any::<u32>(), any::<u32>())
            .prop_map(|(cycle, our, opp)| ServerMessage::Score { cycle, our, opp }),
    ]
}
