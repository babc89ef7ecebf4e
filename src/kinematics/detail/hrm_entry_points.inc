// The entry points every instruction-set namespace of src/kinematics/hrm_kernels.cpp defines the
// same way (included once per namespace, after hrm_lanes.inc and hrm_single.inc); jac_batch is
// defined per namespace, since the best Jacobian kernel depends on the vector width.
void fk_batch(const LaneShape<double>& sh, long count, const double* q, long qs, double* p, long ps, double* f,
              long fs, double* t, long ts) {
  fk_lanes<double, PolySinCos, kLanes>(sh, count, q, qs, p, ps, f, fs, t, ts);
}
void fk_one(const LaneShape<double>& sh, const double* q, double* p, double* f, double* t) {
  fk_single_straight<double, PolySinCos>(sh, q, p, f, t);
}
void inv_batch(const LaneShape<double>& sh, long count, const double* p, long ps, double* q, long qs) {
  inverse_lanes<double, kLanes>(sh, count, p, ps, q, qs);
}
double atan2_one(double y, double x) { return lane_atan2<double>(y, x); }
void sincos_n(const double* x, double* s, double* c, long n) {
  long i = 0;
  for (; i + kLanes <= n; i += kLanes) PolySinCos::apply<kLanes>(x + i, s + i, c + i);
  for (; i < n; ++i) PolySinCos::apply<1>(x + i, s + i, c + i);
}
