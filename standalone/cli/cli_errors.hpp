// How a subcommand body reports failure: our errors become one "clump2d: error: ..." line and a
// CLI exit code, 2 for bad input (InputError), 5 for a write that failed or was refused (OutputError,
// docs/exit-codes.md) and `other_code` for anything else; CLI11's own errors
// pass through. Shared by the subcommands that live in their own files.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

template <class F>
void guarded(F&& f, int other_code = 1) {
  try {
    f();
  } catch (const InputError& e) {
    std::cerr << "clump2d: error: " << e.what() << "\n";
    throw CLI::RuntimeError(2);
  } catch (const OutputError& e) {
    std::cerr << "clump2d: error: " << e.what() << "\n";
    throw CLI::RuntimeError(5);
  } catch (const CLI::Error&) {
    throw;
  } catch (const std::exception& e) {
    std::cerr << "clump2d: error: " << e.what() << "\n";
    throw CLI::RuntimeError(other_code);
  }
}

}  // namespace clump2d
