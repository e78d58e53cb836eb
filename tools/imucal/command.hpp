// Subcommands of the imucal multi-tool. Each returns the process exit code
// (0 success, 1 runtime failure, 2 usage or configuration error). argv[0] is the subcommand name.
#pragma once

namespace imucal::cli {

int run_replay(int argc, char** argv);
int run_sim(int argc, char** argv);
int run_plot(int argc, char** argv);
int run_decode(int argc, char** argv);
int run_emulate(int argc, char** argv);
int run_capture(int argc, char** argv);

}  // namespace imucal::cli
