// An engine is one effect the scene lists (contact law, damping, integrator, controller, ...).
// The scene's ordered engine list is the simulation, as in YADE's O.engines and LAMMPS' fixes: only
// listed engines run, in the listed order. One virtual call per engine per step; inside, an engine
// runs plain loops over the Scene's arrays (no virtual call per contact).
#pragma once

#include <iosfwd>
#include <string>

#include "core/params.hpp"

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
  virtual void save_state(StateWriter&) const {}
  virtual void load_state(StateReader&) {}

  // Extra "key": value pairs for summary.json (e.g. a protocol's results), as JSON text fragments.
  virtual std::string summary_json() const { return {}; }

  const ParamValues& params() const { return params_; }

 protected:
  ParamValues params_;
};

}  // namespace clump2d
