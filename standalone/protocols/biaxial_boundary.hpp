// The boundary of a biaxial test: how a strain rate pair is applied to the specimen and how its
// stress is read. Three kinds, one file pair each: the periodic cell (periodic_cell_boundary.*),
// the box of four walls (wall_box_boundary.*) and the circular specimen's driven layer of grains
// (circular_boundary.*). The stages (biaxial_stage.hpp) only see this interface: a stage decides
// the rates (1/s, compression positive, x lateral and y axial), the boundary applies them.
#pragma once

#include <memory>
#include <string>

#include "core/math2.hpp"
#include "core/scene.hpp"
#include "protocols/biaxial_measure.hpp"
#include "protocols/stress_servo.hpp"

namespace clump2d {

class StateWriter;
class StateReader;
struct Observation;

// The pair of axis servos the servo-controlled stages share (the lateral servo carries its
// integral from consolidation into shear), and the boundary's stiffness estimate (Pa per unit
// strain per axis) they divide by.
struct AxisServos {
  StressServo x, y;
  Vec2 stiffness{0.0, 0.0};
};

// Which axes a servo call drives; the others get rate 0.
struct ServoAxes {
  bool x = true, y = true;
};

class BiaxialBoundary {
 public:
  virtual ~BiaxialBoundary() = default;
  virtual const char* name() const = 0;  // the `boundary` key's value

  // Checks the scene against the boundary (InputError naming the key) and derives what it needs.
  // `fresh`: no protocol state was loaded; `after_compaction`: the run starts after stage compact.
  virtual void setup(Scene& scene, bool fresh, bool after_compaction) = 0;
  // The strain columns count from the setup state (circular) rather than the runner's domain.
  virtual bool strain_reference_at_setup() const { return false; }
  // A cell or box whose area a stage can bring to a volume (compact_volume, constant volume).
  virtual bool has_volume() const { return true; }

  virtual Vec2 domain(const Scene& scene) const = 0;  // width (x), height (y), m
  virtual double area(const Scene& scene) const;      // m^2 per unit thickness
  // The stress the servo and the criteria read, Pa, compression positive; `rates` are the rates
  // last applied (the circular specimen's kinetic term is relative to the driven field).
  virtual Stress2 controlled_stress(const Scene& scene, double area, Vec2 rates) const = 0;
  // Stage compact's mean stress criterion, Pa.
  virtual double compaction_stress(const Scene& scene, double area, Vec2 rates) const;
  virtual double solid_fraction(const Scene& scene, double area) const;

  // Moves the boundary at these rates for this step.
  virtual void apply(Scene& scene, Vec2 rates) = 0;
  // Called on entering stage `stage` (0 compact ... 3 shear).
  virtual void enter_stage(Scene& /*scene*/, int /*stage*/) {}

  // Servo: refreshes the stiffness estimate; returns the rates of the servo-driven `axes` toward
  // sigma0 (the others 0).
  virtual Vec2 servo_stiffness(const Scene& scene) = 0;
  virtual Vec2 servo_rates(const Scene& scene, AxisServos& servos, double sigma0, const Stress2& s, ServoAxes axes);
  virtual void reset_servo() {}
  // A shear that starts without consolidation in this run: the servo starts from the state's stress.
  virtual void start_servo_from(const Scene& /*scene*/, const Stress2& /*s*/, double /*sigma0*/) {}

  virtual bool refine_observation(const Scene& /*scene*/, Observation& /*o*/) const { return false; }
  virtual void save(StateWriter& /*w*/) const {}
  virtual void load(StateReader& /*r*/) {}

 protected:
  double solids_area(const Scene& scene) const;
};

// The boundary named by the `boundary` key; `kinetic`: add the kinetic stress term; `love_in_box`:
// a wall box's servo reads the box's Love stress instead of the wall force.
std::unique_ptr<BiaxialBoundary> make_biaxial_boundary(const std::string& name, bool kinetic, bool love_in_box,
                                                       double circular_layer, double circular_margin,
                                                       double circular_servo_time);

}  // namespace clump2d
