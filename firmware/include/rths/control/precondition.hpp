#pragma once
// Preconditions that the headers state, checked: RTHS_EXPECT(condition) is true when the condition
// holds; when it does not, it calls the installed handler with the file, the line and the
// condition's text, and is false, so that the caller can return something harmless if the handler
// returns.
//
// The default handler stops the program (__builtin_trap): on a rig controller a broken
// precondition is a bug in the caller, and running on with it is worse than stopping (the actuator
// node holds when the commands stop). Tests and host tools install their own with
// set_precondition_handler(). Defining RTHS_NO_PRECONDITION_CHECKS compiles the checks out (the
// condition is then not evaluated). Cost: one branch per check; no heap, no exceptions.

namespace rths::control {

using PreconditionHandler = void (*)(const char* file, int line, const char* condition);

namespace detail {
[[noreturn]] inline void trap_on_violation(const char*, int, const char*) { __builtin_trap(); }
inline PreconditionHandler precondition_handler = trap_on_violation;
}  // namespace detail

// Installs `handler` (nullptr: the default) and returns the one it replaces.
inline PreconditionHandler set_precondition_handler(PreconditionHandler handler) {
  const PreconditionHandler previous = detail::precondition_handler;
  detail::precondition_handler = handler != nullptr ? handler : detail::trap_on_violation;
  return previous;
}

inline bool expect(bool holds, const char* file, int line, const char* condition) {
  if (!holds) detail::precondition_handler(file, line, condition);
  return holds;
}

}  // namespace rths::control

#ifdef RTHS_NO_PRECONDITION_CHECKS
#define RTHS_EXPECT(condition) true
#else
#define RTHS_EXPECT(condition) ::rths::control::expect(static_cast<bool>(condition), __FILE__, __LINE__, #condition)
#endif
