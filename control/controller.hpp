#pragma once
// The one interface of the project's controllers (papers 000, 001, 002 and the
// computed-torque model check): in one lockstep control step at t_k,
//
//   const Output& out = controller.computeOutput(input);   // the law at t_k, from the
//                                                         // measured state; no state change
//   ... apply out to the plant, step the plant ...
//   controller.advance(dt);                               // the internal state (estimates,
//                                                         // delay lines, statistics) t_k -> t_k + dt
//
// `Input` holds the time and the measurements (and, where the law has one, the reference),
// `Output` what the law computed (the command and its terms, for logging). output() is the
// last computeOutput's result; reset() goes back to the initial state. advance() without a
// computeOutput() since the last advance is a logic error (std::logic_error).
//
// A concept rather than a virtual base: the run loop (scenarios/common) is a template over
// the controller, so the step costs no indirect call, and the controllers stay plain value
// types that the tests construct and copy.

#include <concepts>

namespace fbsim::control {

template <class C>
concept Controller = requires(C& c, const C& cc, const typename C::Input& in, double dt) {
  typename C::Input;
  typename C::Output;
  { c.computeOutput(in) } -> std::same_as<const typename C::Output&>;
  { c.advance(dt) } -> std::same_as<void>;
  { cc.output() } -> std::same_as<const typename C::Output&>;
  { c.reset() } -> std::same_as<void>;
};

}  // namespace fbsim::control
