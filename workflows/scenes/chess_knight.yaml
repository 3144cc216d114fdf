# Scene chess_knight (schemas/scene.schema.json).
format: pbd.scene/1
name: chess_knight
description: 'Chess knight move (§5.3.1): move the knight from b1 two squares ahead and one right (c3)
  on a crowded board; the knight''s start orientation varies.'
robot:
  name: albert
  base_pose: [0.22, 0, 0, 0, 0, 0.0]
objects:
  table:
    model: table
    pose: [0.95, 0.0, 0, 0, 0, 0.0]
    description: table in front of the robot, top at 0.72 m
  chessboard:
    model: chessboard
    'on': table/top
    pose: [-0.15, -0.1, 0, 0, 0, 0.0]
  knight: {model: chess_knight, 'on': chessboard/b1}
obstacles:
  pawn_a2: {model: chess_pawn, 'on': chessboard/a2}
  pawn_a7: {model: chess_pawn, 'on': chessboard/a7}
  pawn_b2: {model: chess_pawn, 'on': chessboard/b2}
  pawn_b7: {model: chess_pawn, 'on': chessboard/b7}
  pawn_c2: {model: chess_pawn, 'on': chessboard/c2}
  pawn_c7: {model: chess_pawn, 'on': chessboard/c7}
  pawn_d2: {model: chess_pawn, 'on': chessboard/d2}
  pawn_d7: {model: chess_pawn, 'on': chessboard/d7}
  pawn_e2: {model: chess_pawn, 'on': chessboard/e2}
  pawn_e7: {model: chess_pawn, 'on': chessboard/e7}
  pawn_f2: {model: chess_pawn, 'on': chessboard/f2}
  pawn_f7: {model: chess_pawn, 'on': chessboard/f7}
  pawn_g2: {model: chess_pawn, 'on': chessboard/g2}
  pawn_g7: {model: chess_pawn, 'on': chessboard/g7}
  pawn_h2: {model: chess_pawn, 'on': chessboard/h2}
  pawn_h7: {model: chess_pawn, 'on': chessboard/h7}
  king_e1: {model: chess_king, 'on': chessboard/e1}
  king_e8: {model: chess_king, 'on': chessboard/e8}
  knight_g1: {model: chess_knight, 'on': chessboard/g1}
  knight_b8:
    model: chess_knight
    'on': chessboard/b8
    pose: [0, 0, 0, 0, 0, 3.141593]
randomize:
  knight:
    yaw: [-3.14159265, 3.14159265]
