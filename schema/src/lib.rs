//! The recorded format's shared constants (beside the channel schemas in this folder): what
//! the agent computes and the store orders data sets by, written once. No dependencies, no
//! I/O.

/// The paper's Table 2 attribute names, in the order of its data sets (the reference ARFF
/// files' columns): the `/percept` channel's `attributes` keys and every data set's columns.
pub const TABLE2_ATTRIBUTES: [&str; 14] = [
    "X",
    "Y",
    "Angle",
    "Angle_Ball",
    "Distance_Ball",
    "Distance_Opposite1",
    "Angle_Opposite1",
    "Valid_Opposite1",
    "Distance_Opposite2",
    "Angle_Opposite2",
    "Valid_Opposite2",
    "Angle_Opponent_goal",
    "Distance_Opponent_Goal",
    "Valid_Opponent_Goal",
];
