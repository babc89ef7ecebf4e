#pragma once
// Run-time choice among the instruction-set variants of a kernel table, shared by the
// kinematics kernels (src/kinematics/hrm_kernels.cpp) and the envelope samplers (src/envelope/envelope_kernels.cpp).
//
// Each of those files compiles the same loops several times under `#pragma GCC target` and
// describes each build by a table of function pointers with a `name` ("baseline", "avx2",
// "avx512"). IsaDispatch picks the widest table the CPU runs, lets an environment variable lower
// that choice (never raise it to what the CPU lacks), and lets tests force any usable table.
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <vector>

namespace hrmplan {
namespace detail {

/// True when this CPU can run the named instruction set ("baseline", "avx2", "avx512"); with
/// `need_fma` the AVX variants also need FMA. Off x86 (or without GCC's builtins) only
/// "baseline" runs.
inline bool cpu_has_isa(const std::string& name, bool need_fma) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  __builtin_cpu_init();
  const bool fma = !need_fma || __builtin_cpu_supports("fma");
  if (name == "avx2") return __builtin_cpu_supports("avx2") && fma;
  if (name == "avx512")
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx2") && fma;
#else
  (void)need_fma;
#endif
  return name == "baseline";
}

/// The kernel tables of one file and the one in use. `Table` has a `const char* name`.
template <class Table>
class IsaDispatch {
public:
  /// \param tables   the variants this build has, narrowest (the baseline) first
  /// \param env_var  environment variable that may lower the choice (e.g. HRMPLAN_ENVELOPE_ISA)
  /// \param need_fma whether the AVX variants also use FMA instructions
  IsaDispatch(std::initializer_list<const Table*> tables, const char* env_var, bool need_fma)
      : tables_(tables), need_fma_(need_fma), active_(tables_.front()) {
    for (const Table* t : tables_)
      if (cpu_has_isa(t->name, need_fma_)) active_ = t;
    if (const char* env = std::getenv(env_var))
      if (const Table* t = usable(env)) active_ = t;
  }

  const Table& active() const { return *active_; }  ///< the table in use
  /// Switches to the named table; false (and no change) when this build lacks it or the CPU
  /// cannot run it.
  bool select(const std::string& name) {
    const Table* t = usable(name);
    if (t) active_ = t;
    return t != nullptr;
  }

private:
  const Table* usable(const std::string& name) const {
    for (const Table* t : tables_)
      if (name == t->name && cpu_has_isa(name, need_fma_)) return t;
    return nullptr;
  }

  std::vector<const Table*> tables_;
  bool need_fma_;
  const Table* active_;
};

}  // namespace detail
}  // namespace hrmplan
