#pragma once

namespace rad::cli {
// Runs the `radiosity` command line; returns the exit code (0 ok, 1 failure, 2 bad usage).
int run(int argc, char** argv);
}  // namespace rad::cli
