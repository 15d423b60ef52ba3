// A chessboard calibration target: rows x cols INNER corners (where four squares meet), square side
// `square`, (rows + 1) x (cols + 1) squares. Object frame (docs/conventions.md, docs/formats.md):
// corner (r, c) is at (c * square, r * square, 0); x_o runs along the columns, y_o along the rows,
// z_o into the board (away from the viewer), so (x_o, y_o, z_o) is right-handed.
//
// Which of the four outer corners of the inner grid is (0, 0) is fixed by colour: the square
// diagonally outside corner (0, 0), [-square, 0] x [-square, 0], is black. Square (i, j) (i along
// x_o, j along y_o, both from -1) spans [i S, (i + 1) S] x [j S, (j + 1) S] and is black when
// i + j is even.
//
// Symmetry: the proper motions of the plane that map the inner-corner grid onto itself are the
// half turn about the board centre (always) and, for a square grid (rows == cols), the quarter
// turns. The half turn maps square (i, j) to (cols - 2 - i, rows - 2 - j), which keeps every colour
// when rows + cols is even: both square counts odd (rows, cols even: all four outer corner squares
// black) or both even (rows, cols odd: two opposite corners black, like the 8 x 8 game board). Then
// the labellings (r, c) and (rows - 1 - r, cols - 1 - c) look identical in any image; a detector
// returns one of them and reports the ambiguity. A quarter turn of a square grid keeps the colours
// when rows is even. A mirrored (left-handed) labelling is never a candidate: it would put z_o
// towards the viewer. Boards with rows + cols odd (e.g. 9 x 6, the OpenCV sample) are unambiguous.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace eyeinhand {

struct ChessboardTarget {
  int rows = 6;          // inner corners along y_o
  int cols = 9;          // inner corners along x_o
  double square = 25.0;  // side of a square, in the user's units

  int NumCorners() const { return rows * cols; }
  Eigen::Vector3d Corner(int r, int c) const { return {c * square, r * square, 0.0}; }
  // Square (i, j), i in [-1, cols - 1], j in [-1, rows - 1].
  static bool SquareIsBlack(int i, int j) { return ((i + j) % 2 + 2) % 2 == 0; }
  // rows + cols even: the half turn keeps the colours.
  bool HalfTurnAmbiguous() const { return (rows + cols) % 2 == 0; }
  // Number of proper labellings an image cannot tell apart (1, 2 or 4).
  int AmbiguousLabellings() const {
    if (rows == cols) return rows % 2 == 0 ? 4 : 2;
    return HalfTurnAmbiguous() ? 2 : 1;
  }
};

}  // namespace eyeinhand
