// The fast backend: a primal active-set method over the whole hierarchy, in the spirit of Escande,
// Mansard & Wieber's HQP. Levels are solved in order in the null space of everything frozen above:
//   y = y_start + Z u,   Z (n x r) an orthonormal basis of the null space of the frozen rows.
// Level k minimises  sum (E_k y - f_k)^2 + sum dist(C_k y, [l_k, u_k])^2 (+ lambda^2 |y - y_start|^2)
// subject to the hard constraints: variable bounds and every inequality row of the levels above that
// ended inside its bounds. A violated inequality row of level k is "soft-active": it joins the least
// squares with its violated bound as target, and the line search stops where a row changes side (the
// objective is a C^1 piecewise quadratic). After the level, its equality rows and the inequality rows left
// violated are frozen at their values (Z shrinks), the others become hard constraints for the levels below.
// So are the level's working-set members when each has a nonzero multiplier (beyond the tolerance) at the
// level's optimum: such a member is at its bound at every minimiser of the level (the objective's gradient
// is the same at all of them, so each one's complementarity term is zero), and the levels below, which
// stay among those minimisers, cannot move it. A level pressed against its bounds (a task driving joints
// into their limits) then leaves the levels below no freedom, or less, to search; a level left one direction
// is a line search (solve_line).
//
// Factorizations are reused: Z carries the decomposition of all frozen rows from level to level, and the
// QR of a level's reduced objective doubles as the null-space update when nothing else is active. A working
// set of variable bounds and selection rows only (joint limits) is eliminated instead of factorized, as in
// lexls: its members fix their variables, and the EQP runs over the free directions of Z that keep them,
// found from Y (the orthonormal complement of Z) restricted to the free variables. Warm
// start: the working set and soft states of each level at the previous control cycle are tried first
// (one equality-constrained solve plus a KKT check); the primal iterations only run when the active set
// changed, and then start from the trial's step.
#include <algorithm>
#include <cmath>

#include "internal.hpp"

namespace aeroqp::hqp::detail {

namespace {

constexpr double kDirTol = 1e-13;    // |c . d| below kDirTol |c| |d| is no motion along c
constexpr double kNoMotion = 1e-14;  // |d| below kNoMotion (1 + |y|) is no motion at all
// Variable elimination only runs when the working set is well clear of dependence: every pivot of the QR
// of Y's free rows above kElimMargin x rank_tol (and kElimFloor); otherwise the working set's own QR decides.
constexpr double kElimMargin = 1e3;
constexpr double kElimFloor = 1e-6;

std::size_t at(Index i) { return static_cast<std::size_t>(i); }

/// Row `row` of M times v, for the row's unit column j (find_unit_rows): one product for a selection row
/// (the same value as the full dot product, whose other terms are exact zeros).
double row_dot(const Eigen::MatrixXd& M, Index j, Index row, const Eigen::VectorXd& v) {
  return j >= 0 ? M(row, j) * v[j] : (j == -2 ? 0.0 : M.row(row).dot(v));
}

void find_unit_rows(const Eigen::MatrixXd& M, Index begin, Index rows, std::vector<Index>& unit) {
  // Rows [begin, begin + rows) of M.
  for (Index i = begin; i < begin + rows; ++i) {
    Index j = -2;
    for (Index c = 0; c < M.cols(); ++c) {
      if (M(i, c) == 0.0) continue;
      if (j != -2) {
        j = -1;
        break;
      }
      j = c;
    }
    unit[static_cast<std::size_t>(i)] = j;
  }
}

class ActiveSetLevels {
 public:
  ActiveSetLevels(const Settings& s, Workspace& w) : s_(s), w_(w), a_(w.as), n_(w.n) {}
  SolveStatus run(Results& res);

 private:
  // Hard constraint ids: id < n is the bound of variable id, id >= n is row id - n of C.
  double value(Index id) const { return id < n_ ? w_.y[id] : a_.Cy[id - n_]; }
  double lower(Index id) const { return id < n_ ? w_.lb[id] : w_.lo[id - n_]; }
  double upper(Index id) const { return id < n_ ? w_.ub[id] : w_.up[id - n_]; }
  double norm(Index id) const { return id < n_ ? 1.0 : w_.C_norm[id - n_]; }
  double bound(Index id, int side) const { return side > 0 ? upper(id) : lower(id); }
  // The variable j a hard id acts on alone (its own for a bound, the unit column of a selection row; -1 for
  // a dense row, -2 for a zero row) and its coefficient there: the id's value is coef(id, j) y_j.
  Index unit_var(Index id) const { return id < n_ ? id : a_.C_unit[static_cast<std::size_t>(id - n_)]; }
  double coef(Index id, Index j) const { return id < n_ ? 1.0 : w_.C(id - n_, j); }
  double feas_tol(double b) const { return s_.feasibility_tol * (1.0 + std::abs(b)); }
  bool usable(Index id, int side) const;

  void begin_level(int k);
  void rows_times(const Eigen::MatrixXd& M, const std::vector<Index>& unit, Index begin, Index rows,
                  const Eigen::MatrixXd& basis, Index cols, const Index* selection,
                  Eigen::MatrixXd& out) const;
  void c_times(Index begin, Index rows, const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
  static bool selection_basis(const Eigen::MatrixXd& basis, Index cols, std::vector<Index>& unit);
  void z_changed();
  template <class Dst, class Rhs>
  void z_times(Dst&& dst, const Rhs& B) const;
  bool selection_step();
  void drop_frozen_columns();
  void update_null_space(const WorkingSetQr& qr);
  bool working_set_rows_frozen(Index members);
  void update_null_space_past_working_set();
  bool freeze_strict_on_selection(Index mf, double scale);
  void freeze_past_one_weak_member();
  int solve_level(int k, SolveStatus& status);
  bool solve_equalities();
  bool solve_line();
  bool hard_feasible() const;
  void finish_level(int k);
  bool tight(Index pos) const;
  void eqp();
  bool eqp_eliminated();
  bool eqp_selection();
  bool mark_member_vars(bool on_z);
  void unmark_member_vars(Index members);
  void least_squares_free(Index rp);
  bool selection_least_squares(Index p);
  bool multipliers_eliminated(Index& worst);
  bool multipliers_selection(Index& worst);
  void sync_ws();
  bool drop_pending();
  void build_objective();
  void refresh_residuals();
  double ratio_test(int& kind, Index& which, std::int8_t& side, Index skip_soft) const;
  bool multipliers_ok(Index& worst);
  bool kkt_at_trial(Index& worst);
  void apply_step(double t);
  void add_ws(Index id, std::int8_t side);
  void remove_ws(Index pos);
  void truncate_qr(Index pos);
  void clear_ws();
  void pin_members(Index members, bool strict_only);
  bool soft_from_values();
  bool soft_consistent() const;
  bool set_soft(Index row, std::int8_t state);

  const Settings& s_;
  Workspace& w_;
  ActiveSetWork& a_;
  const Index n_;
  // Current level: rows of E [eb, eb + me), rows of C [ib, ib + mi), objective rows mo.
  Index eb_ = 0, me_ = 0, ib_ = 0, mi_ = 0, mo_ = 0;
  double lambda_ = 0.0;
  // The last EQP factorized the free part of the reduced objective (no damping; with no working set, the
  // whole of it), or the working set left no free direction: reusable for the null-space update when the
  // objective rows are exactly the rows frozen by the level.
  bool objective_qr_reusable_ = false;
  // The last least_squares_free found the objective of full column rank through the QR of M (qr_f): null(M)
  // is empty and qr_m holds no factorization; a reuse then leaves no null space.
  bool objective_spans_ = false;
  // Z is still the identity (nothing frozen yet this solve): products with it are copies.
  bool z_identity_ = true;
  // Z is a signed selection (z_unit, z_col; implicit while Z is the identity): products with it are scaled
  // copies of rows or columns.
  bool z_selection_ = true;
  // The level's rows were selection rows solved on a signed-selection Z (selection_step): it froze the
  // columns in frozen_cols, which the null-space update drops.
  bool selection_step_ = false;
  // The level was solved along the one direction left (solve_line); line_spans_: its rows move along it,
  // so freezing them leaves no freedom.
  bool line_step_ = false, line_spans_ = false;
  // The objective rows (OZ) must be rebuilt (new level, soft states changed); MT must be rebuilt from OZ.
  bool obj_dirty_ = true, mt_dirty_ = true;
  // a_.res holds the objective rows' residuals at the current y (the multiplier check computed them; a move
  // of y clears it): the next EQP does not recompute them.
  bool res_current_ = false;
  // The current level's rows that are not selection rows: of E, of C (-1: not counted yet).
  Index dense_eq_ = -1, dense_in_ = -1;
  // The last EQP eliminated the fixed variables (eqp_eliminated): its objective, qr_m and multipliers are
  // in N coordinates over elim_p_ free directions, with the first elim_members_ working-set members fixed.
  bool eliminated_ = false, eliminated_in_level_ = false;
  // The last EQP was eqp_selection's (an eliminated EQP with N the free columns of Z; its multipliers are
  // multipliers_selection's).
  bool selection_eqp_ = false;
  // qr_s holds the columns of the level's E_k Z that the last selection EQP left free (reset per level).
  bool selection_qr_valid_ = false;
  Index elim_members_ = 0, elim_p_ = 0;
  // The last multiplier check, at the level's optimum (undamped), found strict_members_ of the first
  // checked_members_ working-set members strict (ws_strict): a multiplier of the right sign beyond the
  // tolerance, or an equality (lower = upper). They are frozen with the level's rows. 0 when stale.
  Index checked_members_ = 0, strict_members_ = 0;
  bool all_strict() const { return checked_members_ > 0 && strict_members_ == checked_members_; }
  void record_member(Index pos, bool strict) {
    a_.ws_strict[static_cast<std::size_t>(pos)] = strict;
    strict_members_ += strict;
  }
  // The multiplier check's verdict on the first nw working-set members, wrong_of(i) being member i's
  // multiplier times its side and row norm with the sign that makes it positive when wrong: the most wrong
  // one beyond tol in worst (-1: none), each one's strictness recorded (an equality is strict whatever its
  // sign). True when no member is wrong.
  template <class WrongOf>
  bool judge_members(Index nw, double tol, Index& worst, const WrongOf& wrong_of) {
    double best = tol;
    worst = -1;
    strict_members_ = 0;
    for (Index i = 0; i < nw; ++i) {
      const Index id = a_.ws[static_cast<std::size_t>(i)];
      if (lower(id) == upper(id)) {
        record_member(i, true);
        continue;
      }
      const double wrong = wrong_of(i);
      record_member(i, wrong < -tol);
      if (wrong > best) {
        best = wrong;
        worst = i;
      }
    }
    return worst < 0;
  }
};

bool ActiveSetLevels::usable(Index id, int side) const {
  if (id < 0 || id >= n_ + w_.C.rows() || a_.pinned[static_cast<std::size_t>(id)]) return false;
  if (id < n_ && !w_.has_bounds) return false;
  if (id >= n_ && !a_.hard[static_cast<std::size_t>(id - n_)]) return false;
  return std::isfinite(bound(id, side));
}

void ActiveSetLevels::add_ws(Index id, std::int8_t side) {
  a_.ws.push_back(id);
  a_.ws_side.push_back(side);
  a_.in_ws[static_cast<std::size_t>(id)] = side;
}

void ActiveSetLevels::truncate_qr(Index pos) {
  // The reflectors of the members before pos stay valid; MT loses the ones after (undone in reverse).
  if (pos >= a_.qr_w.size()) return;
  if (!mt_dirty_ && a_.mt_applied > pos) {
    a_.qr_w.apply_q_columns(a_.MT.topLeftCorner(a_.r, mo_), pos, a_.mt_applied);
    a_.mt_applied = pos;
  }
  a_.qr_w.truncate(pos);
}

void ActiveSetLevels::remove_ws(Index pos) {
  a_.in_ws[static_cast<std::size_t>(a_.ws[static_cast<std::size_t>(pos)])] = 0;
  a_.ws.erase(a_.ws.begin() + pos);
  a_.ws_side.erase(a_.ws_side.begin() + pos);
  if (pos < a_.gt_count) {
    const Index r = a_.r;
    for (Index i = pos; i + 1 < a_.gt_count; ++i) {
      a_.GT.col(i).head(r) = a_.GT.col(i + 1).head(r);
      a_.gt_norm[i] = a_.gt_norm[i + 1];
    }
    --a_.gt_count;
  }
  truncate_qr(pos);
}

void ActiveSetLevels::clear_ws() {
  for (Index id : a_.ws) a_.in_ws[static_cast<std::size_t>(id)] = 0;
  a_.ws.clear();
  a_.ws_side.clear();
  a_.gt_count = 0;
  a_.qr_w.truncate(0);
  mt_dirty_ = true;
}

void ActiveSetLevels::pin_members(Index members, bool strict_only) {
  // The first `members` working-set members (with strict_only, those of them that ws_strict marks) are in
  // the span of the rows the level freezes: they hold on every level below and leave the working set for
  // the rest of the solve.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < a_.ws.size(); ++i) {
    const Index id = a_.ws[i];
    if (static_cast<Index>(i) < members && (!strict_only || a_.ws_strict[i])) {
      a_.in_ws[at(id)] = 0;
      a_.pinned[at(id)] = 1;
      continue;
    }
    a_.ws[kept] = id;
    a_.ws_side[kept] = a_.ws_side[i];
    ++kept;
  }
  a_.ws.resize(kept);
  a_.ws_side.resize(kept);
  a_.gt_count = 0;
}

bool ActiveSetLevels::soft_consistent() const {
  for (Index row = ib_; row < ib_ + mi_; ++row) {
    const double v = a_.Cy[row];
    switch (a_.soft[static_cast<std::size_t>(row)]) {
      case 0:
        if (v > w_.up[row] + feas_tol(w_.up[row]) || v < w_.lo[row] - feas_tol(w_.lo[row])) return false;
        break;
      case 1:
        if (v < w_.up[row] - feas_tol(w_.up[row])) return false;
        break;
      default:
        if (v > w_.lo[row] + feas_tol(w_.lo[row])) return false;
        break;
    }
  }
  return true;
}

bool ActiveSetLevels::set_soft(Index row, std::int8_t state) {
  // True when the state changed.
  std::int8_t& st = a_.soft[static_cast<std::size_t>(row)];
  if (st == state) return false;
  st = state;
  obj_dirty_ = mt_dirty_ = true;
  return true;
}

bool ActiveSetLevels::tight(Index pos) const {
  const Index id = a_.ws[static_cast<std::size_t>(pos)];
  const double b = bound(id, a_.ws_side[static_cast<std::size_t>(pos)]);
  return std::abs(b - value(id)) <= feas_tol(b);
}

bool ActiveSetLevels::drop_pending() {
  // Warm-started members not yet at their bound ("pending": the EQP step drives them there).
  bool any = false;
  for (Index pos = static_cast<Index>(a_.ws.size()) - 1; pos >= 0; --pos) {
    if (tight(pos)) continue;
    remove_ws(pos);
    any = true;
  }
  return any;
}

void ActiveSetLevels::sync_ws() {
  // Factorize the working-set members appended since the last call (in null-space coordinates). A member
  // dependent on the ones before it leaves the working set; if pending members are present it is them
  // that leave instead (their targets, not the new member, make the system inconsistent).
  const Index r = a_.r;
  const auto Z = a_.Z.leftCols(r);
  Index i = a_.qr_w.size();
  while (i < static_cast<Index>(a_.ws.size())) {
    const Index id = a_.ws[static_cast<std::size_t>(i)];
    if (i >= r) {  // r members already span the free space: the others are dependent
      if (!drop_pending()) remove_ws(i);
      i = a_.qr_w.size();
      continue;
    }
    if (i >= a_.gt_count) {
      const Index j = unit_var(id);
      if (id < n_) {
        a_.GT.col(i).head(r) = Z.row(id).transpose();
      } else if (j >= 0) {
        a_.GT.col(i).head(r) = w_.C(id - n_, j) * Z.row(j).transpose();
      } else {
        a_.GT.col(i).head(r).noalias() = Z.transpose() * w_.C.row(id - n_).transpose();
      }
      a_.gt_norm[i] = a_.GT.col(i).head(r).norm();
      a_.gt_count = i + 1;
    }
    if (a_.qr_w.append(a_.GT.col(i).head(r), s_.rank_tol * norm(id))) {
      ++i;
      continue;
    }
    if (drop_pending()) {
      i = a_.qr_w.size();
      continue;
    }
    remove_ws(i);
  }
}

bool ActiveSetLevels::soft_from_values() {
  // True when a state changed.
  bool changed = false;
  for (Index i = ib_; i < ib_ + mi_; ++i) {
    const double v = a_.Cy[i];
    const std::int8_t guess = a_.soft_guess[static_cast<std::size_t>(i)];
    std::int8_t st = 0;
    if (v > w_.up[i] + feas_tol(w_.up[i])) {
      st = 1;
    } else if (v < w_.lo[i] - feas_tol(w_.lo[i])) {
      st = -1;
    } else if (guess > 0 && v >= w_.up[i] - feas_tol(w_.up[i])) {
      st = 1;
    } else if (guess < 0 && v <= w_.lo[i] + feas_tol(w_.lo[i])) {
      st = -1;
    }
    changed = set_soft(i, st) || changed;
  }
  return changed;
}

void ActiveSetLevels::apply_step(double t) {
  res_current_ = false;
  w_.y.noalias() += t * a_.d;
  const Index rows = ib_ + mi_;
  if (rows > 0) a_.Cy.head(rows).noalias() += t * a_.Cd.head(rows);
}

void ActiveSetLevels::rows_times(const Eigen::MatrixXd& M, const std::vector<Index>& unit, Index begin,
                                 Index rows, const Eigen::MatrixXd& basis, Index cols, const Index* selection,
                                 Eigen::MatrixXd& out) const {
  // out (rows x cols) = M.middleRows(begin, rows) Z with Z the first cols columns of basis (Z or N), row by
  // row: a selection row is one scaled row of Z. selection: when basis is a signed selection, per column the
  // row of its nonzero (else nullptr).
  const Index r = cols;
  const auto Z = basis.leftCols(r);
  bool dense = true;
  for (Index i = 0; i < rows && dense; ++i) dense = unit[static_cast<std::size_t>(begin + i)] == -1;
  if (dense && rows >= 3 && selection != nullptr) {
    // Z a signed selection: each column of the product is one scaled column of M.
    for (Index c = 0; c < r; ++c) {
      const Index j = selection[c];
      out.col(c).head(rows) = basis(j, c) * M.col(j).segment(begin, rows);
    }
    return;
  }
  if (dense) {
    times(out.topLeftCorner(rows, r), M.middleRows(begin, rows), Z);
    return;
  }
  for (Index i = 0; i < rows; ++i) {
    const Index row = begin + i;
    const Index j = unit[static_cast<std::size_t>(row)];
    if (j >= 0) {  // coefficient loop: a row expression costs more in set-up than a few strided entries
      const double m = M(row, j);
      for (Index c = 0; c < r; ++c) out(i, c) = m * Z(j, c);
    } else if (j == -2) {
      out.row(i).head(r).setZero();
    } else {
      out.row(i).head(r).noalias() = M.row(row).lazyProduct(Z);
    }
  }
}

bool ActiveSetLevels::selection_basis(const Eigen::MatrixXd& basis, Index cols, std::vector<Index>& unit) {
  // True when each of the first cols columns of basis has one nonzero entry (its row in unit). A dense basis
  // is told from its first column's first entries.
  for (Index c = 0; c < cols; ++c) {
    const double* z = basis.col(c).data();
    Index j = -1;
    for (Index i = 0; i < basis.rows(); ++i) {
      if (z[i] == 0.0) continue;
      if (j >= 0) return false;
      j = i;
    }
    if (j < 0) return false;
    unit[at(c)] = j;
  }
  return true;
}

void ActiveSetLevels::z_changed() {
  // After a null-space update by a product or a factorization: Z stays a signed selection when it was one
  // and the level froze selection rows only (through the general path: under active constraints, say);
  // the scan confirms it and finds its columns.
  bool selection = z_selection_ && a_.r > 0;
  for (Index i = eb_; i < eb_ + me_ && selection; ++i) selection = a_.E_unit[at(i)] >= 0;
  for (Index i = ib_; i < ib_ + mi_ && selection; ++i) selection = a_.hard[at(i)] || a_.C_unit[at(i)] >= 0;
  z_selection_ = selection && selection_basis(a_.Z, a_.r, a_.z_unit);
  if (!z_selection_) return;
  std::fill(a_.z_col.begin(), a_.z_col.end(), Index{-1});
  for (Index c = 0; c < a_.r; ++c) a_.z_col[at(a_.z_unit[at(c)])] = c;
}

template <class Dst, class Rhs>
void ActiveSetLevels::z_times(Dst&& dst, const Rhs& B) const {
  // dst (n x B.cols()) <- Z B with Z the first B.rows() columns: on the identity a copy, on a signed
  // selection each row of dst is a scaled row of B or zero.
  const Index r = B.rows();
  if (z_identity_) {
    dst = B;
    return;
  }
  if (!z_selection_) {
    times(dst, a_.Z.leftCols(r), B);
    return;
  }
  // Coefficient loops: a row expression per column of Z costs more in set-up than its one or few entries.
  dst.setZero();
  for (Index col = 0; col < B.cols(); ++col) {
    for (Index c = 0; c < r; ++c) {
      const Index j = a_.z_unit[at(c)];
      dst(j, col) = a_.Z(j, c) * B(c, col);
    }
  }
}

void ActiveSetLevels::c_times(Index begin, Index rows, const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  // out[begin, begin + rows) = C v there; a selection row costs one product (joint limits), so the dense
  // matrix-vector product only runs when most rows are dense.
  Index dense = 0;
  for (Index i = begin; i < begin + rows; ++i) dense += a_.C_unit[static_cast<std::size_t>(i)] == -1;
  if (2 * dense > rows) {
    out.segment(begin, rows).noalias() = w_.C.middleRows(begin, rows) * v;
    return;
  }
  for (Index i = begin; i < begin + rows; ++i) {
    const Index j = a_.C_unit[static_cast<std::size_t>(i)];
    out[i] = j >= 0 ? w_.C(i, j) * v[j] : (j == -2 ? 0.0 : w_.C.row(i).dot(v));
  }
}

void ActiveSetLevels::update_null_space(const WorkingSetQr& qr) {
  // Z <- Z B with B the last r - k columns of Q (k reflectors): an orthonormal basis of the complement of
  // the frozen rows in Z coordinates. Few reflectors: rotate the rows of Z (Q^T applied to Z^T), no B; on
  // a large Z in compact WY form, Z Q = Z - (Z V) T V^T (two blocked products instead of k reflections of
  // every row of Z, cheaper from about 32 x 32 on). Y gains the first k columns of Z Q (the frozen rows'
  // directions) where they come at no extra product.
  const Index r = a_.r, k = qr.size(), r_new = r - k;
  if (r_new == 0) {
    a_.r = 0;
    z_identity_ = false;
    return;
  }
  if (z_identity_) {
    // Z = I: Z Q is Q, its columns from the reflectors alone (no product). Y as on the other paths: kept
    // while the frozen rows are few (elimination below then pays; after a large freeze it did not).
    if (a_.y_valid && 2 * k <= r_new) {
      auto Yk = a_.Y.leftCols(k);
      Yk.setZero();
      Yk.diagonal().setOnes();
      qr.apply_q_columns(Yk, 0, k);
    } else {
      a_.y_valid = false;
    }
    qr.complement_basis(a_.Z.leftCols(r_new));
    z_identity_ = false;
  } else if (2 * k <= r_new && n_ * r < 1024) {
    auto ZT = a_.GT.topLeftCorner(r, n_);
    ZT = a_.Z.leftCols(r).transpose();
    qr.apply_qt_columns(ZT, 0, k);
    if (a_.y_valid) a_.Y.middleCols(n_ - r, k) = ZT.topRows(k).transpose();
    a_.Z.leftCols(r_new) = ZT.middleRows(k, r_new).transpose();
  } else if (2 * k <= r_new) {
    auto V = a_.NW.topLeftCorner(r, k);
    auto T = a_.MT.topLeftCorner(k, k);
    qr.compact_wy(V, T);
    auto ZV = a_.GT.topLeftCorner(n_, k);
    ZV.noalias() = a_.Z.leftCols(r) * V;
    auto W = a_.Znew.middleCols(r_new, k);
    W.noalias() = ZV * T;
    if (a_.y_valid) {
      auto Ynew = a_.Y.middleCols(n_ - r, k);
      Ynew = a_.Z.leftCols(k);
      Ynew.noalias() -= W * V.topRows(k).transpose();
    }
    a_.Znew.leftCols(r_new) = a_.Z.middleCols(k, r_new);
    a_.Znew.leftCols(r_new).noalias() -= W * V.middleRows(k, r_new).transpose();
    a_.Z.swap(a_.Znew);
  } else {
    auto B = a_.GT.topLeftCorner(r, r_new);
    qr.complement_basis(B);
    z_times(a_.Znew.leftCols(r_new), B);
    a_.Z.swap(a_.Znew);
    a_.y_valid = false;  // Y would need the other k columns of Q: a second product as large
  }
  a_.r = r_new;
  z_changed();
}

bool ActiveSetLevels::working_set_rows_frozen(Index members) {
  // True when each of the first `members` working-set members is a variable bound or a unit row on a variable
  // that one of the objective rows also selects alone (a joint limit under a posture task): the rows the
  // level freezes then span the working set's rows.
  auto unit_of = [this](Index row) { return row >= 0 ? a_.E_unit[static_cast<std::size_t>(row)] : a_.C_unit[static_cast<std::size_t>(~row)]; };
  for (Index i = 0; i < mo_; ++i) {
    const Index j = unit_of(a_.obj_rows[static_cast<std::size_t>(i)]);
    if (j >= 0) a_.frozen_var[static_cast<std::size_t>(j)] = 1;
  }
  bool spanned = true;
  for (Index i = 0; i < members && spanned; ++i) {
    const Index id = a_.ws[static_cast<std::size_t>(i)];
    const Index j = unit_var(id);
    spanned = j >= 0 && a_.frozen_var[static_cast<std::size_t>(j)];
  }
  for (Index i = 0; i < mo_; ++i) {
    const Index j = unit_of(a_.obj_rows[static_cast<std::size_t>(i)]);
    if (j >= 0) a_.frozen_var[static_cast<std::size_t>(j)] = 0;
  }
  return spanned;
}

void ActiveSetLevels::update_null_space_past_working_set() {
  // The frozen rows F span the working set's rows G: null(F Z) lies in null(G Z) = Q_W [0; R^rp], and there
  // Q_W [0; b] is in null(F Z) iff b is orthogonal to the free part of Q_W^T (F Z)^T, whose pivoted QR the
  // last EQP computed (qr_m). Z <- Z Q_W [0; last columns of Q_M]: no refactorization of F.
  const Index r = a_.r, nw = a_.qr_w.size(), rp = r - nw;
  const Index r_new = rp > 0 && !objective_spans_ ? rp - a_.qr_m.size() : 0;
  if (r_new == 0) {
    a_.r = 0;
    z_identity_ = false;
    return;
  }
  a_.y_valid = false;  // its complement would cost a product as large as the update
  auto B = a_.GT.topLeftCorner(r, r_new);
  B.topRows(nw).setZero();
  a_.qr_m.complement_basis(B.bottomRows(rp));
  a_.qr_w.apply_q_columns(B, 0, nw);
  z_times(a_.Znew.leftCols(r_new), B);
  a_.Z.swap(a_.Znew);
  a_.r = r_new;
  z_identity_ = false;
  z_changed();
}

void ActiveSetLevels::freeze_past_one_weak_member() {
  // After an eliminated EQP on Z = I whose objective rows span the free variables (M = O N of full column
  // rank, factorized by least_squares_free in qr_f: M P = Q R), with every working-set member strict but
  // one, on variable v: the rows the level freezes and the strict members leave the directions d on the
  // free variables and v with M d_free + o_v d_v = 0 (o_v: the objective rows' column v). With
  // c = Q^T o_v, that is nothing when c's part below the first p rows is above the rank tolerance, and
  // otherwise the one direction d_v = 1, d_free = -P R^-1 c_top: one reflection pass and a triangular
  // solve instead of a factorization of the frozen rows.
  const Index nw = checked_members_, p = elim_p_;
  Index v = -1;
  for (Index i = 0; i < nw; ++i) {
    if (!a_.ws_strict[at(i)]) v = a_.ws_var[at(i)];
  }
  auto c = a_.tmp.head(me_);
  for (Index i = 0; i < me_; ++i) c[i] = w_.E(eb_ + i, v);
  a_.qr_f.apply_qt(c);
  const double tol = std::max(s_.rank_tol * a_.obj_norm.head(me_).maxCoeff(), s_.truncation);
  pin_members(nw, true);
  z_identity_ = false;
  a_.y_valid = false;
  if (linalg::column_norm(c.data() + p, me_ - p) > tol) {
    a_.r = 0;
    return;
  }
  auto x = c.head(p);
  a_.qr_f.solve_r(x);
  auto z = a_.Z.col(0);
  z.setZero();
  for (Index j = 0; j < p; ++j) z[a_.free_var[at(a_.qr_f.perm(j))]] = -x[j];
  z[v] = 1.0;
  z /= linalg::column_norm(z.data(), n_);
  a_.r = 1;
  z_changed();
}

bool ActiveSetLevels::freeze_strict_on_selection(Index mf, double scale) {
  // The null-space update that also freezes the strict working-set members, when each is a variable bound
  // or a selection row on a variable of a signed-selection Z: in Z coordinates its row is then a unit
  // vector e_c, and null([F; e_c ...]) is null(F) restricted to the other coordinates. F (the first mf
  // columns of qr_f, r x mf: the level's frozen rows) loses the strict coordinates' rows, and Z <- Z B
  // with B the complement of what is left, zero at those coordinates. False (nothing done) otherwise.
  if (!z_selection_) return false;
  const Index r = a_.r, checked = checked_members_;
  Index marked = 0;
  bool unit = true;
  for (Index i = 0; i < checked && unit; ++i) {
    if (!a_.ws_strict[at(i)]) continue;
    const Index id = a_.ws[at(i)];
    const Index j = unit_var(id);
    unit = j >= 0 && (z_identity_ || a_.z_col[at(j)] >= 0);
    if (unit && !a_.frozen_var[at(j)]) {
      a_.frozen_var[at(j)] = 1;
      ++marked;
    }
  }
  Index nr = 0;
  if (unit) {
    for (Index c = 0; c < r; ++c) {
      if (!a_.frozen_var[at(z_identity_ ? c : a_.z_unit[at(c)])]) a_.coords[at(nr++)] = c;
    }
  }
  for (Index j = 0; j < n_ && marked > 0; ++j) {
    marked -= a_.frozen_var[at(j)];
    a_.frozen_var[at(j)] = 0;
  }
  if (!unit) return false;
  auto F = a_.qr_f.matrix(r, mf);
  for (Index col = 0; col < mf; ++col) {
    for (Index i = 0; i < nr; ++i) F(i, col) = F(a_.coords[at(i)], col);  // coords ascending: in place
  }
  a_.qr_f.matrix(nr, mf);
  a_.qr_f.factorize_pivoted(std::max(s_.rank_tol * scale, s_.truncation));
  pin_members(checked, true);
  const Index r_new = nr - a_.qr_f.size();
  a_.y_valid = false;  // its complement would cost a product as large as the update
  if (r_new == 0) {
    a_.r = 0;
    z_identity_ = false;
    return true;
  }
  auto Bk = a_.NW.topLeftCorner(nr, r_new);
  a_.qr_f.complement_basis(Bk);
  auto B = a_.GT.topLeftCorner(r, r_new);
  B.setZero();
  for (Index i = 0; i < nr; ++i) B.row(a_.coords[at(i)]) = Bk.row(i);
  z_times(a_.Znew.leftCols(r_new), B);
  a_.Z.swap(a_.Znew);
  a_.r = r_new;
  z_identity_ = false;
  z_changed();
  return true;
}

void ActiveSetLevels::begin_level(int k) {
  const EffectiveLevel& e = w_.levels[static_cast<std::size_t>(k)];
  eb_ = e.eq_begin;
  me_ = e.eq_used;
  ib_ = e.in_begin;
  mi_ = e.in_rows;
  const Index r = a_.r;
  a_.y0 = w_.y;
  objective_qr_reusable_ = selection_step_ = line_step_ = line_spans_ = false;
  eliminated_ = eliminated_in_level_ = selection_eqp_ = false;
  checked_members_ = strict_members_ = 0;
  a_.gt_count = 0;
  a_.qr_w.reset(r);
  obj_dirty_ = mt_dirty_ = true;
  res_current_ = false;
  dense_eq_ = dense_in_ = -1;
  selection_qr_valid_ = false;
  // Values of this level's rows (apply_step only keeps the rows of the levels solved so far current).
  if (mi_ > 0) c_times(ib_, mi_, w_.y, a_.Cy);
  if (z_identity_) {  // rows times the identity
    if (me_ > 0) a_.EZ.topRows(me_) = w_.E.middleRows(eb_, me_);
    if (mi_ > 0) a_.CZ.topRows(mi_) = w_.C.middleRows(ib_, mi_);
  } else {
    const Index* selection = z_selection_ ? a_.z_unit.data() : nullptr;
    if (r > 0 && me_ > 0) rows_times(w_.E, a_.E_unit, eb_, me_, a_.Z, r, selection, a_.EZ);
    if (r > 0 && mi_ > 0) rows_times(w_.C, a_.C_unit, ib_, mi_, a_.Z, r, selection, a_.CZ);
  }
  lambda_ = 0.0;
  if (e.source < 0 || s_.damping.mode == linalg::DampingMode::None) return;
  if (s_.damping.mode == linalg::DampingMode::Constant) {
    lambda_ = s_.damping.lambda;
    return;
  }
  // Variable damping: the smallest singular value of the projected equality rows, estimated by the last
  // pivot of their rank-revealing QR.
  double sigma_min = 0.0;
  if (r > 0 && me_ > 0) {
    a_.qr_f.matrix(r, me_) = a_.EZ.topLeftCorner(me_, r).transpose();
    const double scale = w_.E_norm.segment(eb_, me_).maxCoeff();
    const Index rho = a_.qr_f.factorize_pivoted(std::max(s_.rank_tol * scale, s_.truncation));
    if (rho > 0) sigma_min = std::abs(a_.qr_f.r(rho - 1, rho - 1));
  }
  lambda_ = linalg::damping_factor(s_.damping, sigma_min);
}

void ActiveSetLevels::build_objective() {
  // Objective rows of the current level in Z coordinates: equalities, then soft-active inequalities.
  const Index r = a_.r;
  mo_ = 0;
  for (Index i = 0; i < me_; ++i) {
    const Index row = eb_ + i;
    a_.OZ.row(mo_).head(r) = a_.EZ.row(i).head(r);
    a_.obj_target[mo_] = w_.f[row];
    a_.res[mo_] = w_.f[row] - row_dot(w_.E, a_.E_unit[at(row)], row, w_.y);
    a_.obj_norm[mo_] = w_.E_norm[row];
    a_.obj_rows[static_cast<std::size_t>(mo_)] = row;
    ++mo_;
  }
  for (Index i = 0; i < mi_; ++i) {
    const Index row = ib_ + i;
    const std::int8_t st = a_.soft[static_cast<std::size_t>(row)];
    if (st == 0) continue;
    a_.OZ.row(mo_).head(r) = a_.CZ.row(i).head(r);
    a_.obj_target[mo_] = st > 0 ? w_.up[row] : w_.lo[row];
    a_.res[mo_] = a_.obj_target[mo_] - a_.Cy[row];
    a_.obj_norm[mo_] = w_.C_norm[row];
    a_.obj_rows[static_cast<std::size_t>(mo_)] = ~row;
    ++mo_;
  }
}

void ActiveSetLevels::refresh_residuals() {
  for (Index i = 0; i < mo_; ++i) {
    const Index row = a_.obj_rows[static_cast<std::size_t>(i)];
    a_.res[i] = a_.obj_target[i] - (row >= 0 ? row_dot(w_.E, a_.E_unit[at(row)], row, w_.y) : a_.Cy[~row]);
  }
}

void ActiveSetLevels::eqp() {
  // Equality-constrained least squares from the current y: the working-set constraints pinned at their
  // bounds, the objective rows in least squares; y + d is the minimiser.
  eliminated_ = objective_spans_ = selection_eqp_ = false;
  checked_members_ = 0;
  if (eqp_selection() || eqp_eliminated()) return;
  sync_ws();
  const Index r = a_.r, nw = static_cast<Index>(a_.ws.size());
  const auto Z = a_.Z.leftCols(r);
  for (Index i = 0; i < nw; ++i) {
    const Index id = a_.ws[static_cast<std::size_t>(i)];
    const double b = bound(id, a_.ws_side[static_cast<std::size_t>(i)]);
    const double gap = b - value(id);
    // A member already at its bound (to the feasibility tolerance) does not move: at a degenerate vertex
    // the step is then exactly 0 instead of rounding noise that a dependent constraint would block.
    a_.rhs[i] = std::abs(gap) <= feas_tol(b) ? 0.0 : gap;
  }
  // z = R^-T rhs: the components of the step that reach the working-set bounds.
  auto z = a_.z.head(nw);
  z = a_.rhs.head(nw);
  a_.qr_w.solve_rt(z);
  if (obj_dirty_) {
    build_objective();
    obj_dirty_ = false;
    mt_dirty_ = true;
  } else if (!res_current_) {
    refresh_residuals();
  }
  const Index rp = r - nw;
  // (O Z)^T with Q_W^T applied: its first nw rows act on z, the other rp rows on the free part u. When the
  // working set fixes every free direction (rp = 0) there is no u: neither MT nor g is needed, and MT keeps
  // the state mt_applied records for the next EQP of the level.
  auto MT = a_.MT.topLeftCorner(r, mo_);
  auto g = a_.g.head(mo_);
  if (rp > 0) {
    g = a_.res.head(mo_);
    const Index to_apply = mt_dirty_ ? nw : nw - a_.mt_applied;
    if (mo_ > 0 && 2 * rp * nw + rp * mo_ < 2 * to_apply * mo_) {
      // Many objective rows, few free directions (a large objective near a vertex): form the null space N_W
      // of the working set instead of reflecting every objective row; only the free rows of MT are needed.
      auto NW = a_.NW.topLeftCorner(r, rp);
      NW.setZero();
      NW.bottomRows(rp).setIdentity();
      a_.qr_w.apply_q_columns(NW, 0, nw);
      MT.bottomRows(rp).noalias() = NW.transpose() * a_.OZ.topLeftCorner(mo_, r).transpose();
      auto yz = a_.dy.head(r);
      yz.head(nw) = z;
      yz.tail(rp).setZero();
      a_.qr_w.apply_q(yz);
      g.noalias() -= a_.OZ.topLeftCorner(mo_, r) * yz;
      mt_dirty_ = true;
    } else {
      if (mt_dirty_) {
        MT = a_.OZ.topLeftCorner(mo_, r).transpose();
        a_.mt_applied = 0;
        mt_dirty_ = false;
      }
      if (a_.mt_applied < nw) {
        a_.qr_w.apply_qt_columns(MT, a_.mt_applied, nw);
        a_.mt_applied = nw;
      }
      if (nw > 0) times(g, MT.topRows(nw).transpose(), z, true, -1.0);
    }
  }
  auto u = a_.u.head(rp);
  objective_qr_reusable_ = false;
  if (lambda_ > 0.0 && rp > 0) {
    // min |M u - g|^2 + lambda^2 |u + hat|^2, hat = free part of Q_W^T Z^T (y - y_start).
    a_.tmp.head(n_) = w_.y - a_.y0;
    a_.hat.head(r).noalias() = Z.transpose() * a_.tmp.head(n_);
    if (nw > 0) a_.qr_w.apply_qt(a_.hat.head(r));
    auto S = a_.qr_l.matrix(mo_ + rp, rp);
    S.topRows(mo_) = MT.bottomRows(rp).transpose();
    S.bottomRows(rp).setZero();
    S.bottomRows(rp).diagonal().setConstant(lambda_);
    a_.qr_l.factorize(false, 0.0);
    auto rhs2 = a_.tmp.head(mo_ + rp);
    rhs2.head(mo_) = g;
    rhs2.tail(rp) = -lambda_ * a_.hat.segment(nw, rp);
    a_.qr_l.apply_qt(rhs2);
    u = rhs2.head(rp);
    a_.qr_l.r_block(rp).solveInPlace(u);
  } else if (rp > 0 && mo_ > 0) {
    a_.qr_m.matrix(rp, mo_) = MT.bottomRows(rp);
    least_squares_free(rp);
    objective_qr_reusable_ = true;
  } else {
    u.setZero();
    objective_qr_reusable_ = rp == 0 && lambda_ == 0.0 && mo_ > 0;
  }
  auto dy = a_.dy.head(r);
  dy.head(nw) = z;
  dy.tail(rp) = u;
  if (nw > 0) a_.qr_w.apply_q(dy);
  z_times(a_.d, dy);
  const Index rows = ib_ + mi_;
  if (rows > 0) c_times(0, rows, a_.d, a_.Cd);
}

void ActiveSetLevels::least_squares_free(Index rp) {
  // u (rp) <- the minimum-norm minimiser of |M u - g| (g = the first mo_ entries of a_.g) through the
  // rank-revealing QR of M^T (filled into qr_m): M^T P = Q_M [R11 R12].
  auto u = a_.u.head(rp);
  const auto g = a_.g.head(mo_);
  const double scale = a_.obj_norm.head(mo_).maxCoeff();
  const double tol = std::max(s_.rank_tol * scale, s_.truncation);
  objective_spans_ = false;
  if (mo_ > rp) {
    // More objective rows than free directions (a level pressed against its working set, the minimum-norm
    // level): the pivoted QR of M itself, M P = Q R (mo x rp, in qr_f). Of full column rank, the minimiser
    // is unique, u = P R^-1 (Q^T g)_rp, from one factorization instead of M^T's and then [R11 R12]^T's;
    // the objective rows then span every free direction: nothing is left for the null-space update.
    a_.qr_f.matrix(mo_, rp) = a_.qr_m.matrix(rp, mo_).transpose();
    if (a_.qr_f.factorize_pivoted(tol) == rp) {
      auto h = a_.tmp.head(mo_);
      h = g;
      a_.qr_f.apply_qt(h);
      a_.qr_f.solve_r(h.head(rp));
      for (Index j = 0; j < rp; ++j) u[a_.qr_f.perm(j)] = h[j];
      objective_spans_ = true;
      return;
    }
  }
  const Index rho = a_.qr_m.factorize_pivoted(tol);
  auto h = a_.tmp.head(mo_);
  for (Index j = 0; j < mo_; ++j) h[j] = g[a_.qr_m.perm(j)];
  if (rho == mo_) {
    u.head(rho) = h;
    a_.qr_m.solve_rt(u.head(rho), rho);
  } else if (rho > 0) {
    // Dependent objective rows: least squares on L = [R11 R12]^T (mo x rho, full column rank).
    auto L = a_.qr_l.matrix(mo_, rho);
    L.setZero();
    for (Index i = 0; i < rho; ++i) {
      for (Index j = i; j < mo_; ++j) L(j, i) = a_.qr_m.r(i, j);
    }
    a_.qr_l.factorize(false, 0.0);
    a_.qr_l.apply_qt(h);
    u.head(rho) = h.head(rho);
    a_.qr_l.r_block(rho).solveInPlace(u.head(rho));
  }
  u.tail(rp - rho).setZero();
  a_.qr_m.apply_q(u);
}

bool ActiveSetLevels::eqp_eliminated() {
  // The EQP by variable elimination, when every working-set member is a variable bound or a selection row
  // (joint limits): each fixes one variable. The directions of Z that keep them are those with zero fixed
  // components orthogonal to Y (the frozen rows), i.e. the null space N of Y's free rows: one QR of
  // (n - members) x (n - r) instead of the working set's r x members QR and the reflection of every
  // objective row. Off (false) with damping, no member, or a member set near dependence.
  const Index r = a_.r, nw = static_cast<Index>(a_.ws.size()), ny = n_ - r;
  if (!a_.y_valid || lambda_ > 0.0 || nw == 0 || nw > r) return false;
  const Index p = r - nw, nf = n_ - nw;  // each member fixing a variable of its own: nf - ny = p
  bool any_soft = false;
  for (Index i = 0; i < mi_ && !any_soft; ++i) any_soft = a_.soft[at(ib_ + i)] != 0;
  // Worth it when the working set's QR has many members to factorize (the first EQP of a level) or the
  // objective rows are selection rows; not to add one member to a dense objective (the incremental QR then
  // costs one reflection per objective row, elimination a product of every dense row with N).
  if (dense_eq_ < 0) {
    dense_eq_ = dense_in_ = 0;
    for (Index i = eb_; i < eb_ + me_; ++i) dense_eq_ += a_.E_unit[at(i)] == -1;
    for (Index i = ib_; i < ib_ + mi_; ++i) dense_in_ += a_.C_unit[at(i)] == -1;
  }
  const Index dense = dense_eq_ + (any_soft ? dense_in_ : 0);  // the objective rows not selection rows
  const Index mo = me_ + (any_soft ? mi_ : 0);
  const Index pending = eliminated_in_level_ ? 1 : nw - a_.qr_w.size();
  if (dense * n_ * p + nf * ny * (ny + p) > pending * r * (nw + mo)) return false;
  if (!mark_member_vars(false)) return false;
  for (Index v = 0, free = 0; v < n_; ++v) {
    if (!a_.fixed_var[at(v)]) a_.free_var[at(free++)] = v;
  }
  unmark_member_vars(nw);
  if (ny > 0) {
    auto M = a_.qr_y.matrix(nf, ny);
    for (Index i = 0; i < nf; ++i) M.row(i) = a_.Y.row(a_.free_var[at(i)]).head(ny);
    if (a_.qr_y.factorize_pivoted(std::max(kElimFloor, kElimMargin * s_.rank_tol)) < ny) return false;
  }
  auto N = a_.N.leftCols(p);
  if (ny > 0) {
    auto B = a_.NW.topLeftCorner(nf, p);
    a_.qr_y.complement_basis(B);
    for (Index i = 0; i < nw; ++i) N.row(a_.ws_var[at(i)]).setZero();
    for (Index i = 0; i < nf; ++i) N.row(a_.free_var[at(i)]) = B.row(i);
  } else {  // nothing frozen: N is the selection of the free variables, column i on free_var[i]
    N.setZero();
    for (Index i = 0; i < p; ++i) N(a_.free_var[at(i)], i) = 1.0;
  }
  // dp: the fixed variables to their bounds (a member at its bound to the tolerance does not move), the
  // free ones by the least-norm change that keeps the frozen rows (Y^T dp = 0), orthogonal to N.
  a_.dp.setZero();
  bool moves = false;
  for (Index i = 0; i < nw; ++i) {
    const Index id = a_.ws[at(i)], j = a_.ws_var[at(i)];
    const double b = bound(id, a_.ws_side[at(i)]), gap = b - value(id);
    if (std::abs(gap) <= feas_tol(b)) continue;
    a_.dp[j] = gap / coef(id, j);
    moves = true;
  }
  if (moves && ny > 0) {
    // Y_free P = Q [R; 0]: dp_free = -Q [R^-T P^T h; 0] with h = Y_fixed^T dp_fixed.
    auto h = a_.nu.head(ny);
    h.setZero();
    for (Index i = 0; i < nw; ++i) {
      const Index j = a_.ws_var[at(i)];
      if (a_.dp[j] != 0.0) h.noalias() += a_.dp[j] * a_.Y.row(j).head(ny).transpose();
    }
    auto t = a_.tmp.head(nf);
    for (Index i = 0; i < ny; ++i) t[i] = -h[a_.qr_y.perm(i)];
    a_.qr_y.solve_rt(t.head(ny), ny);
    t.tail(nf - ny).setZero();
    a_.qr_y.apply_q(t);
    for (Index i = 0; i < nf; ++i) a_.dp[a_.free_var[at(i)]] = t[i];
  }
  // Objective rows in N coordinates (equalities, then soft-active inequalities); g = their residuals after
  // dp. The level's rows times N as blocks (the soft rows picked from all of C's).
  // N a signed selection pays (a column copy per column) on 3 or more dense rows, as rows_times takes it;
  // with nothing frozen it is one by construction, its columns' rows the free variables.
  const bool blocks = me_ >= 3 || (any_soft && mi_ >= 3);
  const bool n_selection = p > 0 && blocks && (ny == 0 || selection_basis(a_.N, p, a_.basis_unit));
  const Index* selection = n_selection ? (ny == 0 ? a_.free_var.data() : a_.basis_unit.data()) : nullptr;
  if (p > 0 && me_ > 0) rows_times(w_.E, a_.E_unit, eb_, me_, a_.N, p, selection, a_.OZ);
  if (p > 0 && any_soft) rows_times(w_.C, a_.C_unit, ib_, mi_, a_.N, p, selection, a_.CN);
  mo_ = 0;
  for (Index i = 0; i < me_; ++i) {
    const Index row = eb_ + i;
    a_.obj_target[mo_] = w_.f[row];
    a_.res[mo_] = w_.f[row] - row_dot(w_.E, a_.E_unit[at(row)], row, w_.y);
    a_.g[mo_] = a_.res[mo_] - row_dot(w_.E, a_.E_unit[at(row)], row, a_.dp);
    a_.obj_norm[mo_] = w_.E_norm[row];
    a_.obj_rows[at(mo_)] = row;
    ++mo_;
  }
  for (Index i = 0; i < mi_; ++i) {
    const Index row = ib_ + i;
    const std::int8_t st = a_.soft[at(row)];
    if (st == 0) continue;
    if (p > 0) a_.OZ.row(mo_).head(p) = a_.CN.row(i).head(p);
    a_.obj_target[mo_] = st > 0 ? w_.up[row] : w_.lo[row];
    a_.res[mo_] = a_.obj_target[mo_] - a_.Cy[row];
    a_.g[mo_] = a_.res[mo_] - row_dot(w_.C, a_.C_unit[at(row)], row, a_.dp);
    a_.obj_norm[mo_] = w_.C_norm[row];
    a_.obj_rows[at(mo_)] = ~row;
    ++mo_;
  }
  obj_dirty_ = mt_dirty_ = true;  // OZ holds N coordinates: the general EQP rebuilds it
  res_current_ = false;
  auto u = a_.u.head(p);
  if (p > 0 && mo_ > 0) {
    a_.qr_m.matrix(p, mo_) = a_.OZ.topLeftCorner(mo_, p).transpose();
    least_squares_free(p);
    objective_qr_reusable_ = true;
  } else {
    u.setZero();
    objective_qr_reusable_ = p == 0 && mo_ > 0;
  }
  a_.d = a_.dp;
  if (ny == 0) {
    for (Index i = 0; i < p; ++i) a_.d[a_.free_var[at(i)]] += u[i];
  } else if (p > 0) {
    times(a_.d, N, u, true);
  }
  const Index rows = ib_ + mi_;
  if (rows > 0) c_times(0, rows, a_.d, a_.Cd);
  eliminated_ = eliminated_in_level_ = true;
  elim_members_ = nw;
  elim_p_ = p;
  return true;
}

bool ActiveSetLevels::mark_member_vars(bool on_z) {
  // Each working-set member's variable (unit_var) into ws_var and marked in fixed_var: true when every
  // member acts on a variable alone, no two on the same one and (on_z) each on a variable of the signed
  // selection Z. Otherwise false, the marks cleared.
  const Index nw = static_cast<Index>(a_.ws.size());
  for (Index i = 0; i < nw; ++i) {
    const Index j = unit_var(a_.ws[at(i)]);
    if (j < 0 || (on_z && a_.z_col[at(j)] < 0) || a_.fixed_var[at(j)]) {
      unmark_member_vars(i);
      return false;
    }
    a_.fixed_var[at(j)] = 1;
    a_.ws_var[at(i)] = j;
  }
  return true;
}

void ActiveSetLevels::unmark_member_vars(Index members) {
  for (Index i = 0; i < members; ++i) a_.fixed_var[at(a_.ws_var[at(i)])] = 0;
}

bool ActiveSetLevels::eqp_selection() {
  // The EQP on a signed-selection Z other than the identity (a level above froze selection rows: the vehicle
  // yaw), with the level's equality rows as the objective and every working-set member a variable bound or
  // a selection row on a variable that a column of Z moves. Each member then fixes one coordinate of u
  // (y + Z u) and the least squares is over the columns of E_k Z of the free coordinates: no factorization of
  // the working set (the general path) or of the frozen rows' free part (eqp_eliminated). The state left is
  // an eliminated EQP's, N (the free columns of Z, in coords) left for finish_level's null-space update.
  const Index r = a_.r, nw = static_cast<Index>(a_.ws.size());
  if (z_identity_ || !z_selection_ || lambda_ > 0.0 || mi_ > 0 || me_ == 0 || nw == 0 || nw > r) return false;
  if (!mark_member_vars(true)) return false;
  Index p = 0;  // the free coordinates, in a_.coords
  for (Index c = 0; c < r; ++c) {
    if (!a_.fixed_var[at(a_.z_unit[at(c)])]) a_.coords[at(p++)] = c;
  }
  unmark_member_vars(nw);
  // The fixed coordinates to their members' bounds (a member at its bound to the tolerance does not move).
  auto u = a_.dy.head(r);
  u.setZero();
  for (Index i = 0; i < nw; ++i) {
    const Index id = a_.ws[at(i)], j = a_.ws_var[at(i)], c = a_.z_col[at(j)];
    const double b = bound(id, a_.ws_side[at(i)]), gap = b - value(id);
    if (std::abs(gap) <= feas_tol(b)) continue;
    u[c] = gap / (coef(id, j) * a_.Z(j, c));
  }
  // The objective in the free coordinates: the free columns of E_k Z, g = the residuals after the fixed
  // coordinates' move (a multiplier check at this point left the residuals current).
  mo_ = me_;
  for (Index i = 0; i < me_; ++i) {
    const Index row = eb_ + i;
    a_.obj_target[i] = w_.f[row];
    if (!res_current_) a_.res[i] = w_.f[row] - row_dot(w_.E, a_.E_unit[at(row)], row, w_.y);
    a_.obj_norm[i] = w_.E_norm[row];
    a_.obj_rows[at(i)] = row;
    double g = a_.res[i];
    for (Index k = 0; k < nw; ++k) {
      const Index c = a_.z_col[at(a_.ws_var[at(k)])];
      g -= a_.EZ(i, c) * u[c];
    }
    a_.g[i] = g;
  }
  if (p > 0 && !(p <= me_ && selection_least_squares(p))) {
    auto MT = a_.qr_m.matrix(p, mo_);
    for (Index i = 0; i < me_; ++i) {
      for (Index q = 0; q < p; ++q) MT(q, i) = a_.EZ(i, a_.coords[at(q)]);
    }
    least_squares_free(p);
    for (Index q = 0; q < p; ++q) u[a_.coords[at(q)]] = a_.u[q];
  }
  objective_qr_reusable_ = true;
  z_times(a_.d, u);
  if (ib_ > 0) c_times(0, ib_, a_.d, a_.Cd);
  obj_dirty_ = mt_dirty_ = true;  // the general EQP rebuilds the objective rows (OZ)
  res_current_ = false;
  eliminated_ = eliminated_in_level_ = selection_eqp_ = true;
  elim_members_ = nw;
  elim_p_ = p;
  return true;
}

bool ActiveSetLevels::selection_least_squares(Index p) {
  // eqp_selection's least squares over the free coordinates a_.coords[0, p) when their columns of E_k Z are
  // of full column rank (p <= me_): u on them (into a_.dy) by the Givens QR of those columns (qr_s), updated
  // from the level's last selection EQP - the columns no longer free leave it, the newly free ones are
  // appended - instead of a pivoted factorization per EQP (an exchange in the working set changes one or
  // two). False, qr_s left invalid, when a column is within the rank tolerance of the others' span: the
  // rank-revealing least_squares_free decides then.
  linalg::GivensQr& qr = a_.qr_s;
  if (!selection_qr_valid_) qr.reset(me_);
  selection_qr_valid_ = false;
  const auto free_coord = [&](Index c) {
    for (Index q = 0; q < p; ++q) {
      if (a_.coords[at(q)] == c) return true;
    }
    return false;
  };
  for (Index pos = qr.size() - 1; pos >= 0; --pos) {
    if (!free_coord(qr.id(pos))) qr.remove(pos);
  }
  const double tol = std::max(s_.rank_tol * a_.obj_norm.head(me_).maxCoeff(), s_.truncation);
  for (Index q = 0; q < p; ++q) {
    const Index c = a_.coords[at(q)];
    bool held = false;
    for (Index pos = 0; pos < qr.size() && !held; ++pos) held = qr.id(pos) == c;
    if (!held && !qr.append(a_.EZ.col(c).data(), c, tol)) return false;
  }
  qr.solve(a_.g.data(), a_.u.data());
  for (Index k = 0; k < p; ++k) a_.dy[qr.id(k)] = a_.u[k];
  selection_qr_valid_ = objective_spans_ = true;
  return true;
}

bool ActiveSetLevels::multipliers_selection(Index& worst) {
  // Stationarity in Z coordinates after eqp_selection: the gradient (E_k Z)^T (E_k y - f) vanishes on the
  // free coordinates (the least squares' minimiser) and is mu_i a_i on member i's coordinate c, its row in Z
  // coordinates being a_i e_c (a_i = its coefficient times Z(j, c)).
  const Index r = a_.r, nw = elim_members_;
  refresh_residuals();
  res_current_ = true;
  auto g = a_.grad.head(r);  // minus the gradient
  times(g, a_.EZ.topLeftCorner(me_, r).transpose(), a_.res.head(me_));
  const bool ok = judge_members(nw, s_.feasibility_tol * (1.0 + g.norm()), worst, [&](Index i) {
    const Index id = a_.ws[at(i)], j = a_.ws_var[at(i)], c = a_.z_col[at(j)];
    const double a = coef(id, j) * a_.Z(j, c);
    return -a_.ws_side[at(i)] * (g[c] / a) * std::abs(a);
  });
  checked_members_ = ok ? nw : 0;  // selection EQPs are undamped
  return ok;
}

bool ActiveSetLevels::multipliers_eliminated(Index& worst) {
  // Stationarity in y after an eliminated EQP: grad = Y nu + sum_i mu_i c_i e_{j_i} (member i: c_i y_{j_i}
  // at its bound). The free rows give nu (least squares on Y's free rows, exact at the EQP's minimiser),
  // the fixed ones each mu_i: the same multipliers as the working set's QR gives in Z coordinates.
  const Index r = a_.r, nw = elim_members_, ny = n_ - r, nf = n_ - nw;
  Eigen::VectorXd& gy = a_.gy;
  gy.setZero();
  for (Index i = 0; i < mo_; ++i) {
    const Index row = a_.obj_rows[at(i)];
    const bool eq = row >= 0;
    const Eigen::MatrixXd& M = eq ? w_.E : w_.C;
    const Index mrow = eq ? row : ~row, j = eq ? a_.E_unit[at(row)] : a_.C_unit[at(~row)];
    const double resid = (eq ? row_dot(w_.E, j, row, w_.y) : a_.Cy[~row]) - a_.obj_target[i];
    if (j >= 0) {
      gy[j] += M(mrow, j) * resid;
    } else if (j == -1) {
      gy.noalias() += resid * M.row(mrow).transpose();
    }
  }
  // |Z^T grad| and |Z_j| from Y (Z Z^T + Y Y^T = I): products with the n - r columns of Y, not the r of Z.
  auto nu = a_.nu.head(ny);
  auto yg = a_.grad.head(ny);
  times(yg, a_.Y.leftCols(ny).transpose(), gy);
  const double gnorm = std::sqrt(std::max(0.0, gy.squaredNorm() - yg.squaredNorm()));
  if (ny > 0) {
    auto x = a_.tmp.head(nf);
    for (Index i = 0; i < nf; ++i) x[i] = gy[a_.free_var[at(i)]];
    a_.qr_y.apply_qt(x);
    auto nu_p = a_.rhs.head(ny);
    nu_p = x.head(ny);
    a_.qr_y.solve_r(nu_p);
    for (Index i = 0; i < ny; ++i) nu[a_.qr_y.perm(i)] = nu_p[i];
  }
  const bool ok = judge_members(nw, s_.feasibility_tol * (1.0 + gnorm), worst, [&](Index i) {
    const Index id = a_.ws[at(i)], j = a_.ws_var[at(i)];
    const double c = coef(id, j);
    const double mu = (gy[j] - (ny > 0 ? a_.Y.row(j).head(ny).dot(nu) : 0.0)) / c;
    const double zj = std::sqrt(std::max(0.0, 1.0 - (ny > 0 ? a_.Y.row(j).head(ny).squaredNorm() : 0.0)));
    return a_.ws_side[at(i)] * mu * std::abs(c) * zj;
  });
  checked_members_ = ok ? nw : 0;  // eliminated EQPs are undamped
  return ok;
}

double ActiveSetLevels::ratio_test(int& kind, Index& which, std::int8_t& side, Index skip_soft) const {
  double t = 1.0;
  kind = 0;
  // Overflow-safe norms: on extreme inputs a plain norm is inf and every direction test would pass.
  const double dn = linalg::column_norm(a_.d.data(), n_);
  // A step at rounding level is no motion: nothing can block it (otherwise a constraint dependent on the
  // working set would be added, dropped as dependent and added again).
  if (dn <= kNoMotion * (1.0 + linalg::column_norm(w_.y.data(), n_))) return t;
  // |c . d| negligible against |c| |d| (never when that product overflows).
  auto negligible = [dn](double cd, double c_norm) {
    const double thr = kDirTol * c_norm * dn;
    return std::isfinite(thr) && std::abs(cd) <= thr;
  };
  auto consider = [&](double tr, int k, Index id, std::int8_t sd) {
    tr = std::max(0.0, tr);
    if (tr < t) {
      t = tr;
      kind = k;
      which = id;
      side = sd;
    }
  };
  if (w_.has_bounds) {
    for (Index j = 0; j < n_; ++j) {
      if (a_.in_ws[static_cast<std::size_t>(j)] || a_.pinned[static_cast<std::size_t>(j)]) continue;
      const double dj = a_.d[j];
      if (negligible(dj, 1.0)) continue;
      if (dj > 0.0 && std::isfinite(w_.ub[j])) consider((w_.ub[j] - w_.y[j]) / dj, 1, j, 1);
      if (dj < 0.0 && std::isfinite(w_.lb[j])) consider((w_.lb[j] - w_.y[j]) / dj, 1, j, -1);
    }
  }
  for (Index row = 0; row < ib_; ++row) {
    const std::size_t id = static_cast<std::size_t>(n_ + row);
    if (!a_.hard[static_cast<std::size_t>(row)] || a_.in_ws[id] || a_.pinned[id]) continue;
    const double dr = a_.Cd[row];
    if (negligible(dr, w_.C_norm[row])) continue;
    if (dr > 0.0 && std::isfinite(w_.up[row])) consider((w_.up[row] - a_.Cy[row]) / dr, 1, n_ + row, 1);
    if (dr < 0.0 && std::isfinite(w_.lo[row])) consider((w_.lo[row] - a_.Cy[row]) / dr, 1, n_ + row, -1);
  }
  for (Index row = ib_; row < ib_ + mi_; ++row) {
    if (row == skip_soft) continue;
    const double dr = a_.Cd[row];
    if (negligible(dr, w_.C_norm[row])) continue;
    const double v = a_.Cy[row];
    switch (a_.soft[static_cast<std::size_t>(row)]) {
      case 0:  // satisfied row: breakpoint where it leaves its bounds
        if (dr > 0.0 && std::isfinite(w_.up[row])) consider((w_.up[row] - v) / dr, 2, row, 1);
        if (dr < 0.0 && std::isfinite(w_.lo[row])) consider((w_.lo[row] - v) / dr, 2, row, -1);
        break;
      case 1:  // above its upper bound: breakpoint where it comes back inside
        if (dr < 0.0) consider((w_.up[row] - v) / dr, 2, row, 0);
        break;
      default:  // below its lower bound
        if (dr > 0.0) consider((w_.lo[row] - v) / dr, 2, row, 0);
        break;
    }
  }
  return t;
}

bool ActiveSetLevels::multipliers_ok(Index& worst) {
  // Stationarity in Z coordinates: grad = G^T mu with G the working-set rows. An upper-bound member needs
  // mu <= 0 and a lower-bound member mu >= 0; the most violated one leaves the working set.
  if (selection_eqp_) return multipliers_selection(worst);
  if (eliminated_) return multipliers_eliminated(worst);
  const Index r = a_.r, nw = static_cast<Index>(a_.ws.size());
  worst = -1;
  checked_members_ = 0;
  if (nw == 0) return true;
  refresh_residuals();
  res_current_ = true;
  // g = O^T res: minus the gradient O^T (O y - target) of the level's objective (and of the damping), and
  // so mu minus the multipliers.
  auto g = a_.grad.head(r);
  times(g, a_.OZ.topLeftCorner(mo_, r).transpose(), a_.res.head(mo_));
  if (lambda_ > 0.0) {
    a_.hat.head(n_) = w_.y - a_.y0;
    g.noalias() -= (lambda_ * lambda_) * (a_.Z.leftCols(r).transpose() * a_.hat.head(n_));
  }
  const double gnorm = g.norm();
  a_.qr_w.apply_qt(g);
  auto mu = a_.mu.head(nw);
  mu = g.head(nw);
  a_.qr_w.solve_r(mu);
  const bool ok = judge_members(nw, s_.feasibility_tol * (1.0 + gnorm), worst, [&](Index i) {
    return -a_.ws_side[static_cast<std::size_t>(i)] * mu[i] * a_.gt_norm[i];
  });
  // Damped, the level's rows are frozen at a point that does not minimise its own objective: the
  // multipliers then say nothing about the levels below.
  checked_members_ = ok && lambda_ == 0.0 ? nw : 0;
  return ok;
}

bool ActiveSetLevels::hard_feasible() const {
  // The current y keeps the variable bounds and the hard rows of the levels above (working-set members
  // aside: they are at their bounds by construction).
  if (w_.has_bounds) {
    for (Index j = 0; j < n_; ++j) {
      if (a_.in_ws[static_cast<std::size_t>(j)] || a_.pinned[static_cast<std::size_t>(j)]) continue;
      if (!(w_.y[j] <= w_.ub[j] + feas_tol(w_.ub[j]) && w_.y[j] >= w_.lb[j] - feas_tol(w_.lb[j]))) return false;
    }
  }
  for (Index row = 0; row < ib_; ++row) {
    const std::size_t id = static_cast<std::size_t>(n_ + row);
    if (!a_.hard[static_cast<std::size_t>(row)] || a_.in_ws[id] || a_.pinned[id]) continue;
    if (!(a_.Cy[row] <= w_.up[row] + feas_tol(w_.up[row]) && a_.Cy[row] >= w_.lo[row] - feas_tol(w_.lo[row]))) {
      return false;
    }
  }
  return true;
}

bool ActiveSetLevels::kkt_at_trial(Index& worst) {
  // The trial point y + d is the level's optimum when it keeps the hard constraints, the soft states are
  // consistent with its values and the multipliers have their signs. When only a multiplier is wrong and the
  // level has no inequality rows (no soft states to settle), y stays at the trial point, the primal
  // iterations' first iterate, with worst the member to drop: they would step there again and repeat the
  // multiplier check. Otherwise y is put back (d is kept) and worst = -1.
  apply_step(1.0);
  worst = -1;
  const bool feasible = hard_feasible() && soft_consistent();
  if (feasible && multipliers_ok(worst)) return true;
  if (feasible && mi_ == 0 && worst >= 0) return false;
  worst = -1;
  res_current_ = false;
  w_.y = a_.y0;
  const Index rows = ib_ + mi_;
  if (rows > 0) c_times(0, rows, w_.y, a_.Cy);
  return false;
}

int ActiveSetLevels::solve_level(int k, SolveStatus& status) {
  begin_level(k);
  if (me_ == 0 && mi_ == 0) return 0;
  if (a_.r == 0) {  // no freedom left: the level is evaluated, not solved
    soft_from_values();
    return 0;
  }
  if (a_.r == 1 && mi_ == 0 && me_ > 0 && lambda_ == 0.0 && solve_line()) return 1;
  const bool warm = s_.warm_start && a_.guess_valid;
  const bool guessed = warm && a_.guess_count[static_cast<std::size_t>(k)] > 0;
  int it = 0;
  // An equality level with nothing guessed: the warm trial would be the EQP from an empty working set, which
  // is the lean equality step; that runs in its place (the inherited working set dropped as the trial would)
  // and, when it fails, the iterations below start without repeating it. Cold, only from an empty one.
  const bool lean = mi_ == 0 && lambda_ == 0.0 && !guessed && (warm || a_.ws.empty());
  if (lean) {
    clear_ws();
    ++it;
    if (solve_equalities()) return it;
  }
  const int cap = iteration_cap(s_, w_, me_ + mi_);
  // Keep the working set inherited from the level above (active at the current y) for the cold path.
  a_.ws_init.assign(a_.ws.begin(), a_.ws.end());
  a_.ws_init_side.assign(a_.ws_side.begin(), a_.ws_side.end());
  bool done = false;
  // After a failed warm trial y is back at its start with the trial's working set: the trial's d is the
  // first step of the primal iterations (the same EQP), unless the soft states change before them. A trial
  // that failed on a multiplier alone left y at the trial point instead (trial_worst: the member to drop).
  bool trial_step = false;
  Index trial_worst = -1;
  if (warm && !lean) {
    clear_ws();
    const std::size_t base = static_cast<std::size_t>(k) * static_cast<std::size_t>(n_);
    for (Index i = 0; i < a_.guess_count[static_cast<std::size_t>(k)]; ++i) {
      const Index id = a_.guess_ws[base + static_cast<std::size_t>(i)];
      const std::int8_t sd = a_.guess_side[base + static_cast<std::size_t>(i)];
      if (usable(id, sd) && !a_.in_ws[static_cast<std::size_t>(id)]) add_ws(id, sd);
    }
    for (Index row = ib_; row < ib_ + mi_; ++row) set_soft(row, a_.soft_guess[static_cast<std::size_t>(row)]);
    ++it;
    eqp();
    trial_step = a_.d.allFinite();
    done = trial_step && kkt_at_trial(trial_worst);
  }
  if (!done) {
    // Primal active set from y_start. After a failed warm trial the guessed working set is kept: its
    // members not yet at their bound are driven there by the EQP steps (feasible all the way, since they
    // start inside their bounds), so a cycle whose active set changed by a few constraints costs a few
    // iterations instead of a cold start. Cold: the working set inherited from the level above.
    if (!warm) {
      clear_ws();
      for (std::size_t i = 0; i < a_.ws_init.size(); ++i) add_ws(a_.ws_init[i], a_.ws_init_side[i]);
    }
    if (soft_from_values()) trial_step = false;
    if (trial_worst >= 0) {  // y at the trial point: the member with the wrong multiplier leaves
      remove_ws(trial_worst);
      trial_step = false;
    }
    Index last_flip = -1;
    while (true) {
      if (trial_step) {
        trial_step = false;
      } else {
        if (++it > cap) {
          status = SolveStatus::MaxIterations;
          objective_qr_reusable_ = false;
          break;
        }
        eqp();
        if (!a_.d.allFinite()) {  // overflow on extreme inputs: keep the last feasible iterate
          status = SolveStatus::NumericalFailure;
          objective_qr_reusable_ = false;
          break;
        }
      }
      int kind = 0;
      Index which = -1;
      std::int8_t side = 0;
      const double t = ratio_test(kind, which, side, last_flip);
      apply_step(t);
      last_flip = -1;
      if (kind == 1) {
        add_ws(which, side);
        continue;
      }
      if (kind == 2) {
        set_soft(which, side);
        if (t == 0.0) last_flip = which;
        continue;
      }
      Index worst = -1;
      if (multipliers_ok(worst)) {
        // A row let through a breakpoint (the one just flipped back inside is not blocked on the next
        // step, against cycling at a kink) may have left its bounds: then its state is wrong and the
        // point is not optimal for the true objective; restart from consistent states.
        if (soft_consistent()) break;
        checked_members_ = 0;
        soft_from_values();
        continue;
      }
      remove_ws(worst);
    }
  }
  return it;
}

bool ActiveSetLevels::solve_line() {
  // One direction left (y + t z, z the unit column of Z) and equality rows only: the level's objective is
  // the quadratic |a t - g|^2 (a = E_k z, g = the residuals at y), whose minimiser over the feasible
  // interval of t (which holds 0: y is feasible) is its unconstrained one, a . g / |a|^2, cut at the first
  // hard constraint the ray meets: one ratio test, no factorization. Rows with a at rounding level do not
  // move y (the minimum-norm step, as the least squares would take). The constraint that cuts the step is
  // the working set handed down. a is scaled by its largest entry (no underflow of the squares); false
  // (nothing done) when the step overflows, which the general path handles.
  double amax = 0.0;
  for (Index i = 0; i < me_; ++i) amax = std::max(amax, std::abs(a_.EZ(i, 0)));
  double aa = 0.0, ag = 0.0;
  if (amax > 0.0) {
    for (Index i = 0; i < me_; ++i) {
      const Index row = eb_ + i;
      const double a = a_.EZ(i, 0) / amax, g = w_.f[row] - row_dot(w_.E, a_.E_unit[at(row)], row, w_.y);
      aa += a * a;
      ag += a * g;
    }
  }
  const double tol = std::max(s_.rank_tol * w_.E_norm.segment(eb_, me_).maxCoeff(), s_.truncation);
  const bool spans = amax * std::sqrt(aa) > tol;
  const double t = spans ? ag / aa / amax : 0.0;
  if (!std::isfinite(t)) return false;
  line_step_ = true;
  line_spans_ = spans;
  clear_ws();
  if (t == 0.0) return true;
  a_.d = t * a_.Z.col(0);
  if (ib_ > 0) c_times(0, ib_, a_.d, a_.Cd);
  int kind = 0;
  Index which = -1;
  std::int8_t side = 0;
  apply_step(ratio_test(kind, which, side, -1));
  if (kind == 1) add_ws(which, side);
  return true;
}

bool ActiveSetLevels::solve_equalities() {
  // A level of equality rows with nothing active and no damping: its step is the minimum-norm least-squares
  // solution over y + Z u, the level's optimum when it keeps every hard constraint (what the general path's
  // first EQP and ratio test would conclude), from one pivoted QR of (E_k Z)^T that the null-space update
  // reuses (selection rows on a signed-selection Z need none: selection_step). Otherwise y is restored and
  // the general path runs.
  const Index r = a_.r;
  mo_ = me_;
  for (Index i = 0; i < me_; ++i) {
    const Index row = eb_ + i;
    a_.obj_rows[at(i)] = row;
    a_.obj_norm[i] = w_.E_norm[row];
    a_.g[i] = w_.f[row] - row_dot(w_.E, a_.E_unit[at(row)], row, w_.y);
  }
  const bool selection = selection_step();
  if (!selection) {
    a_.qr_m.matrix(r, me_) = a_.EZ.topLeftCorner(me_, r).transpose();
    least_squares_free(r);
  }
  z_times(a_.d, a_.u.head(r));
  if (!a_.d.allFinite()) return false;
  if (ib_ > 0) c_times(0, ib_, a_.d, a_.Cd);
  apply_step(1.0);
  if (!hard_feasible()) {
    w_.y = a_.y0;
    if (ib_ > 0) c_times(0, ib_, w_.y, a_.Cy);
    return false;
  }
  objective_qr_reusable_ = true;
  selection_step_ = selection;
  return true;
}

bool ActiveSetLevels::selection_step() {
  // Selection rows on distinct variables, Z a signed selection: (E_k Z)^T has one nonzero m_i =
  // E(row_i, j_i) Z(j_i, c_i) per column, the columns are orthogonal, and its pivoted QR keeps those with
  // |m_i| > tol (its reflectors are exact signed swaps): the minimum-norm step is u_{c_i} = g_i / m_i, the
  // values the QR gives, and the level freezes columns c_i of Z. False (nothing set) when the rows are not
  // such, or two select the same variable.
  if (!z_selection_) return false;
  Index marked = 0;
  bool distinct = true;
  for (; marked < me_; ++marked) {
    const Index j = a_.E_unit[at(eb_ + marked)];
    distinct = j >= 0 && !a_.frozen_var[at(j)];
    if (!distinct) break;
    a_.frozen_var[at(j)] = 1;
  }
  for (Index i = 0; i < marked; ++i) a_.frozen_var[at(a_.E_unit[at(eb_ + i)])] = 0;
  if (!distinct) return false;
  const double tol = std::max(s_.rank_tol * a_.obj_norm.head(me_).maxCoeff(), s_.truncation);
  auto u = a_.u.head(a_.r);
  u.setZero();
  a_.frozen_cols.clear();
  for (Index i = 0; i < me_; ++i) {
    const Index row = eb_ + i, j = a_.E_unit[at(row)], c = z_identity_ ? j : a_.z_col[at(j)];
    if (c < 0) continue;  // a variable the levels above froze: the row is zero in Z coordinates
    const double m = w_.E(row, j) * a_.Z(j, c);
    if (!(std::abs(m) > tol)) continue;
    u[c] = a_.g[i] / m;
    a_.frozen_cols.push_back(c);
  }
  return true;
}

void ActiveSetLevels::drop_frozen_columns() {
  // The null-space update after selection_step: the level's rows span exactly the directions of the frozen
  // columns, so Z loses them (what is left stays a signed selection, each column moved by its one nonzero).
  // Y gains them while the frozen rows are few, as in update_null_space.
  const Index r = a_.r, k = static_cast<Index>(a_.frozen_cols.size()), r_new = r - k;
  if (k == 0) return;
  if (r_new == 0) {
    a_.r = 0;
    z_identity_ = false;
    return;
  }
  if (z_identity_) {  // z_unit and z_col are implicit on the identity
    for (Index j = 0; j < n_; ++j) a_.z_unit[at(j)] = a_.z_col[at(j)] = j;
    z_identity_ = false;
  }
  if (a_.y_valid && 2 * k <= r_new) {
    for (Index i = 0; i < k; ++i) {
      const Index c = a_.frozen_cols[at(i)], j = a_.z_unit[at(c)];
      auto y = a_.Y.col(n_ - r + i);
      y.setZero();
      y[j] = a_.Z(j, c);
    }
  } else {
    a_.y_valid = false;
  }
  for (Index c : a_.frozen_cols) {
    const Index j = a_.z_unit[at(c)];
    a_.Z(j, c) = 0.0;
    a_.z_col[at(j)] = -1;
    a_.z_unit[at(c)] = -1;
  }
  Index kept = 0;
  for (Index c = 0; c < r; ++c) {
    const Index j = a_.z_unit[at(c)];
    if (j < 0) continue;
    if (kept != c) {
      a_.Z(j, kept) = a_.Z(j, c);
      a_.Z(j, c) = 0.0;
      a_.z_unit[at(kept)] = j;
      a_.z_col[at(j)] = kept;
    }
    ++kept;
  }
  a_.r = r_new;
}

void ActiveSetLevels::finish_level(int k) {
  const Index r = a_.r;
  // Remember this level's active set for the next cycle.
  const std::size_t base = static_cast<std::size_t>(k) * static_cast<std::size_t>(n_);
  const Index nw = std::min<Index>(static_cast<Index>(a_.ws.size()), n_);
  for (Index i = 0; i < nw; ++i) {
    a_.guess_ws[base + static_cast<std::size_t>(i)] = a_.ws[static_cast<std::size_t>(i)];
    a_.guess_side[base + static_cast<std::size_t>(i)] = a_.ws_side[static_cast<std::size_t>(i)];
  }
  a_.guess_count[static_cast<std::size_t>(k)] = nw;
  for (Index row = ib_; row < ib_ + mi_; ++row) {
    a_.soft_guess[static_cast<std::size_t>(row)] = a_.soft[static_cast<std::size_t>(row)];
  }
  // Inequality rows: violated ones are frozen at their value, the others become hard constraints; those
  // at a bound join the working set handed to the next level.
  Index mf = me_;
  bool objective_is_frozen = true;
  for (Index i = 0; i < mi_; ++i) {
    const Index row = ib_ + i;
    const double v = a_.Cy[row];
    const double viol = v > w_.up[row] ? v - w_.up[row] : (v < w_.lo[row] ? w_.lo[row] - v : 0.0);
    const double b = v > w_.up[row] ? w_.up[row] : w_.lo[row];
    const std::int8_t st = a_.soft[static_cast<std::size_t>(row)];
    if (viol > s_.slack_tol * (1.0 + std::abs(b))) {
      a_.hard[static_cast<std::size_t>(row)] = 0;
      if (st == 0) objective_is_frozen = false;
      if (r > 0) a_.qr_f.matrix(r, me_ + mi_).col(mf).head(r) = a_.CZ.row(i).head(r).transpose();
      ++mf;
      continue;
    }
    a_.hard[static_cast<std::size_t>(row)] = 1;
    if (st != 0) objective_is_frozen = false;
    if (r == 0) continue;
    if (std::isfinite(w_.up[row]) && std::abs(v - w_.up[row]) <= feas_tol(w_.up[row])) {
      add_ws(n_ + row, 1);
    } else if (std::isfinite(w_.lo[row]) && std::abs(v - w_.lo[row]) <= feas_tol(w_.lo[row])) {
      add_ws(n_ + row, -1);
    }
  }
  // No level below: nothing uses the null space any more.
  if (r == 0 || mf == 0 || k + 1 == static_cast<int>(w_.levels.size())) return;
  if (line_step_) {
    if (line_spans_) {
      a_.r = 0;
      z_identity_ = false;
    }
    return;
  }
  if (selection_step_) {
    drop_frozen_columns();
    return;
  }
  // Null-space update Z <- Z B, B an orthonormal basis of the complement of the frozen rows (in Z coords).
  const bool reuse = objective_qr_reusable_ && objective_is_frozen && mo_ == mf;
  // The working-set members are frozen too when their multipliers say so (all_strict) or when the
  // level's rows already span theirs (working_set_rows_frozen): the null space is then that of the members
  // and the objective rows, which the EQP's factorizations give.
  if (eliminated_) {
    if (reuse && (all_strict() || working_set_rows_frozen(elim_members_))) {
      // The frozen rows span the fixed variables' rows: null(F Z) lies in span(N), where it is the
      // complement of the objective's QR (qr_m, in N coordinates). Z <- N (last columns of Q_M).
      pin_members(elim_members_, false);
      const Index p = elim_p_, r_new = p > 0 && !objective_spans_ ? p - a_.qr_m.size() : 0;
      z_identity_ = false;
      if (r_new == 0) {
        a_.r = 0;
        return;
      }
      auto B = a_.GT.topLeftCorner(p, r_new);
      a_.qr_m.complement_basis(B);
      if (selection_eqp_) {  // N: the free columns of Z (a_.coords), formed only here
        a_.N.leftCols(p).setZero();
        for (Index q = 0; q < p; ++q) {
          const Index c = a_.coords[at(q)], j = a_.z_unit[at(c)];
          a_.N(j, q) = a_.Z(j, c);
        }
      }
      times(a_.Znew.leftCols(r_new), a_.N.leftCols(p), B);
      a_.Z.swap(a_.Znew);
      a_.r = r_new;
      a_.y_valid = false;
      z_changed();
      return;
    }
    if (reuse && objective_spans_ && z_identity_ && mi_ == 0 && checked_members_ > 0 &&
        strict_members_ + 1 == checked_members_) {
      freeze_past_one_weak_member();
      return;
    }
  } else if (reuse && a_.qr_w.size() > 0 && (all_strict() || working_set_rows_frozen(a_.qr_w.size()))) {
    pin_members(a_.qr_w.size(), false);
    update_null_space_past_working_set();
    return;
  }
  const WorkingSetQr* qr = &a_.qr_m;
  if (!eliminated_ && reuse && a_.qr_w.size() == 0 && objective_spans_) {
    a_.r = 0;
    z_identity_ = false;
    return;
  }
  if (eliminated_ || !(reuse && a_.qr_w.size() == 0)) {
    // The strict working-set members' rows (in Z coordinates) follow the level's.
    const Index checked = checked_members_, strict = checked > 0 ? strict_members_ : 0;
    auto F = a_.qr_f.matrix(r, mf + strict);
    if (me_ > 0) F.leftCols(me_) = a_.EZ.topLeftCorner(me_, r).transpose();
    double scale = me_ > 0 ? w_.E_norm.segment(eb_, me_).maxCoeff() : 0.0;
    for (Index i = 0; i < mi_; ++i) {
      if (!a_.hard[static_cast<std::size_t>(ib_ + i)]) scale = std::max(scale, w_.C_norm[ib_ + i]);
    }
    if (strict > 0 && freeze_strict_on_selection(mf, scale)) return;
    const auto Z = a_.Z.leftCols(r);
    for (Index i = 0, col = mf; i < checked; ++i) {
      if (!a_.ws_strict[at(i)]) continue;
      const Index id = a_.ws[at(i)];
      if (id < n_) {
        F.col(col) = Z.row(id).transpose();
      } else {
        F.col(col).noalias() = Z.transpose() * w_.C.row(id - n_).transpose();
      }
      scale = std::max(scale, norm(id));
      ++col;
    }
    a_.qr_f.factorize_pivoted(std::max(s_.rank_tol * scale, s_.truncation));
    qr = &a_.qr_f;
    if (strict > 0) pin_members(checked, true);
  }
  if (qr->size() > 0) update_null_space(*qr);
}

SolveStatus ActiveSetLevels::run(Results& res) {
  // Start from the point of the bounds closest to 0 (feasible for level 0's hard constraints).
  w_.y.setZero();
  if (w_.has_bounds) w_.y = w_.y.cwiseMax(w_.lb).cwiseMin(w_.ub);
  a_.Z.setZero();  // the identity: a zero fill and the diagonal cost less than setIdentity's per-entry test
  a_.Z.diagonal().setOnes();
  a_.r = n_;
  z_identity_ = z_selection_ = true;
  // Y (the frozen rows' span) is only of use to variable elimination, on bounds and inequality rows.
  a_.y_valid = w_.has_bounds || w_.C.rows() > 0;
  std::fill(a_.hard.begin(), a_.hard.end(), std::int8_t{0});
  std::fill(a_.pinned.begin(), a_.pinned.end(), std::int8_t{0});
  clear_ws();
  if (w_.has_bounds) {
    for (Index j = 0; j < n_; ++j) {
      if (w_.y[j] == w_.ub[j]) {
        add_ws(j, 1);
      } else if (w_.y[j] == w_.lb[j]) {
        add_ws(j, -1);
      }
    }
  }
  // Unit columns of the rows the assembly rewrote since they were last found; the lock level's rows are
  // rewritten every cycle, the minimum-norm level's are the identity (set once, by setup_active_set).
  for (std::size_t t = 0; t < w_.task_rows.size(); ++t) {
    const Workspace::TaskRows& rows = w_.task_rows[t];
    if (a_.unit_writes[t] == rows.writes) continue;
    a_.unit_writes[t] = rows.writes;
    find_unit_rows(rows.eq ? w_.E : w_.C, rows.first, rows.rows, rows.eq ? a_.E_unit : a_.C_unit);
  }
  if (w_.lock_level >= 0) {
    const EffectiveLevel& lock = w_.levels[static_cast<std::size_t>(w_.lock_level)];
    find_unit_rows(w_.E, lock.eq_begin, lock.eq_rows, a_.E_unit);
  }
  if (w_.C.rows() > 0) c_times(0, w_.C.rows(), w_.y, a_.Cy);
  SolveStatus status = SolveStatus::Solved;
  res.iterations = 0;
  for (std::size_t k = 0; k < w_.levels.size(); ++k) {
    const int it = solve_level(static_cast<int>(k), status);
    finish_level(static_cast<int>(k));
    const int source = w_.levels[k].source;
    if (source >= 0) {
      res.level_iterations[source] = it;
      res.level_damping[source] = lambda_;
    }
    res.iterations += it;
  }
  a_.guess_valid = true;
  // The variable bounds hold for every level whatever happened above: on extreme inputs (products beyond
  // double range) the arithmetic can break that, and then x is put back inside and the solve reported as
  // a numerical failure, never as solved.
  if (w_.has_bounds) {
    bool outside = false;
    for (Index j = 0; j < n_; ++j) {
      double& y = w_.y[j];
      if (y >= w_.lb[j] - feas_tol(w_.lb[j]) && y <= w_.ub[j] + feas_tol(w_.ub[j])) continue;
      outside = true;
      y = std::isfinite(y) ? std::min(std::max(y, w_.lb[j]), w_.ub[j]) : std::min(std::max(0.0, w_.lb[j]), w_.ub[j]);
    }
    if (outside) status = SolveStatus::NumericalFailure;
  }
  return status;
}

}  // namespace

void setup_active_set(Workspace& w) {
  ActiveSetWork& a = w.as;
  const Index n = w.n, mc = w.C.rows();
  Index eq_max = 0, in_max = 0;
  for (const EffectiveLevel& e : w.levels) {
    eq_max = std::max(eq_max, e.eq_rows);
    in_max = std::max(in_max, e.in_rows);
  }
  const Index obj_max = std::max<Index>(eq_max + in_max, 1);
  a.Z.setIdentity(n, n);
  a.Znew.setZero(n, n);
  a.r = n;
  a.Y.setZero(n, n);
  a.y_valid = true;
  a.N.setZero(n, n);
  a.CN.setZero(std::max<Index>(in_max, 1), n);
  a.qr_y.reserve(n, n);
  for (Eigen::VectorXd* v : {&a.dp, &a.gy, &a.nu}) v->setZero(n);
  a.ws_var.assign(static_cast<std::size_t>(n), 0);
  a.free_var.assign(static_cast<std::size_t>(n), 0);
  a.fixed_var.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::VectorXd* v : {&a.y0, &a.d, &a.dy, &a.grad, &a.mu, &a.rhs, &a.z, &a.u, &a.hat}) v->setZero(n);
  a.g.setZero(obj_max);
  a.tmp.setZero(obj_max + n);
  a.Cy.setZero(mc);
  a.Cd.setZero(mc);
  a.EZ.setZero(std::max<Index>(eq_max, 1), n);
  a.CZ.setZero(std::max<Index>(in_max, 1), n);
  a.OZ.setZero(obj_max, n);
  a.MT.setZero(n, obj_max);
  a.obj_target.setZero(obj_max);
  a.obj_norm.setZero(obj_max);
  a.res.setZero(obj_max);
  a.obj_rows.assign(static_cast<std::size_t>(obj_max), 0);
  a.GT.setZero(n, n);
  a.qr_w.reserve(n);
  a.NW.setZero(n, n);
  a.E_unit.assign(static_cast<std::size_t>(w.E.rows()), -1);
  for (const EffectiveLevel& e : w.levels) {
    if (e.source != kNormLevel) continue;
    for (Index i = 0; i < n; ++i) a.E_unit[static_cast<std::size_t>(e.eq_begin + i)] = i;
  }
  a.C_unit.assign(static_cast<std::size_t>(mc), -1);
  a.unit_writes.assign(w.task_rows.size(), 0);
  a.basis_unit.assign(static_cast<std::size_t>(n), -1);
  a.z_unit.assign(static_cast<std::size_t>(n), -1);
  a.z_col.assign(static_cast<std::size_t>(n), -1);
  a.frozen_cols.clear();
  a.frozen_cols.reserve(static_cast<std::size_t>(n));
  a.gt_norm.setZero(n);
  a.frozen_var.assign(static_cast<std::size_t>(n), 0);
  a.gt_count = 0;
  a.mt_applied = 0;
  a.qr_m.reserve(n, obj_max);
  a.qr_l.reserve(obj_max + n, n);
  a.qr_s.reserve(eq_max, n);
  // F: a level's frozen rows and its strict working-set members; also M (objective rows x free directions)
  a.qr_f.reserve(std::max(n, obj_max), obj_max + n);
  a.ws.clear();
  a.ws.reserve(static_cast<std::size_t>(n + mc + 1));
  a.ws_side.clear();
  a.ws_side.reserve(static_cast<std::size_t>(n + mc + 1));
  a.ws_init.reserve(static_cast<std::size_t>(n + mc + 1));
  a.ws_init_side.reserve(static_cast<std::size_t>(n + mc + 1));
  a.in_ws.assign(static_cast<std::size_t>(n + mc), 0);
  a.pinned.assign(static_cast<std::size_t>(n + mc), 0);
  a.ws_strict.assign(static_cast<std::size_t>(n + mc + 1), 0);
  a.coords.assign(static_cast<std::size_t>(n), 0);
  a.hard.assign(static_cast<std::size_t>(mc), 0);
  a.soft.assign(static_cast<std::size_t>(mc), 0);
  a.soft_guess.assign(static_cast<std::size_t>(mc), 0);
  a.guess_ws.assign(w.levels.size() * static_cast<std::size_t>(n), 0);
  a.guess_side.assign(w.levels.size() * static_cast<std::size_t>(n), 0);
  a.guess_count.assign(w.levels.size(), 0);
  a.guess_valid = false;
}

SolveStatus solve_active_set(const Settings& settings, Workspace& w, Results& res) {
  return ActiveSetLevels(settings, w).run(res);
}

}  // namespace aeroqp::hqp::detail
