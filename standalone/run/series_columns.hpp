// The series.csv columns, one table: each column's name, unit, how it is printed and where its
// value comes from. The header line, series.columns.json, the row text and the Python module's
// series_columns()/series_units() all come from it, so a column is added in one place.
#pragma once

#include <span>
#include <string>

#include "core/scene.hpp"
#include "protocols/observables.hpp"

namespace clump2d {

// Everything one series.csv row prints: the observation and the scene's clock, stage, energy
// ledger, dt and largest overlap at the time it was taken.
struct SeriesRowValues {
  long long step = 0;
  double time = 0.0;
  std::string stage;
  Observation o;
  double elastic = 0.0;
  EnergyLedger energy;
  double energy_error = 0.0, dt = 0.0, max_overlap_ratio = 0.0;
};

struct SeriesColumn {
  enum class Kind { integer, text, real };
  const char* name;
  const char* unit;  // unit and meaning, series.columns.json (no quote or backslash)
  Kind kind;
  int digits;  // significant digits of a real in series.csv (%.<digits>g)
  // The value, by kind (the other two are null).
  double (*real)(const SeriesRowValues&) = nullptr;
  long long (*integer)(const SeriesRowValues&) = nullptr;
  const std::string& (*text)(const SeriesRowValues&) = nullptr;
  // series.columns.json groups a few columns per line; true where a new line starts (kept so the
  // file stays byte-identical to the one written before the table).
  bool new_line = false;
};

// The columns, in series.csv order.
std::span<const SeriesColumn> series_columns();

const std::string& series_header();      // the header line of series.csv, without the newline
const std::string& series_units_json();  // series.columns.json (JSON object: column -> unit and meaning)

// One series.csv row, newline included.
std::string format_series_row(const SeriesRowValues& v);

}  // namespace clump2d
