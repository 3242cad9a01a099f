// An engine is one effect the scene lists (contact law, damping, integrator, controller, ...).
// The scene's ordered engine list is the simulation, as in YADE's O.engines and LAMMPS' fixes: only
// listed engines run, in the listed order. One virtual call per engine per step; inside, an engine
// runs plain loops over the Scene's arrays (no virtual call per contact).
//
// Engine is only what every engine is: a step, its setup, its state and its parameters. What some
// engines are besides is a role of its own, an interface the engine also derives from, which a
// user finds by one dynamic_cast over the listed engines when it sets up (never per step or per
// contact): a contact law is a ContactModel (core/contact_model.hpp: its friction limit and the
// stage override of its mu), a controller that runs a test is a Protocol (protocols/protocol.hpp:
// its stages, observations, strain reference and results). How a law fuses the dashpot listed
// after it is the laws' own business (plugin/contact_law.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/scene.hpp"

namespace clump2d {

struct Scene;
class StateWriter;
class StateReader;

class Engine {
 public:
  explicit Engine(ParamValues params) : params_(std::move(params)) {}
  virtual ~Engine() = default;

  virtual const char* type() const = 0;

  // Called once, after the scene is built and before the first step (and again after a restart).
  virtual void setup(Scene&) {}
  // Called every step, in the listed order.
  virtual void step(Scene&) = 0;

  // Internal state that must survive a checkpoint (servo integrators, stage counters, ...).
  // load_state is called before setup (on --resume, and on --from for an engine that
  // continues_from_state), so that setup can keep what was restored instead of recomputing it.
  virtual void save_state(StateWriter&) const {}
  virtual void load_state(StateReader&) {}

  // True for an engine whose state is derived from the mechanics it runs on (the collider's Verlet
  // references, the timestep's estimate) and may therefore be carried into another scene that
  // starts --from a saved state, when the engine's type and parameters are the same: the run then
  // continues bit for bit. Controllers (a protocol starting a new test) answer false.
  virtual bool continues_from_state() const { return false; }

  // The values this engine keeps per contact between steps (its springs), named, with how each
  // turns when a pair is turned round (scene.hpp, HistorySlot); none by default. The scene puts
  // every engine's slots side by side (PairHistoryLayout) and tells each its offset there.
  virtual std::vector<HistorySlot> history_slots() const { return {}; }
  void set_history_offset(std::size_t offset) { history_offset_ = offset; }
  std::size_t history_offset() const { return history_offset_; }

  const ParamValues& params() const { return params_; }

 protected:
  ParamValues params_;
  std::size_t history_offset_ = 0;
};

}  // namespace clump2d
