#pragma once
// The subcommands of `motl`. Each takes the arguments after its name and returns the exit code.

namespace motl::tools {

int cmd_sim(int argc, char** argv);
int cmd_vlp16_dump(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_train_legs(int argc, char** argv);
int cmd_train_upper_body(int argc, char** argv);
int cmd_bag(int argc, char** argv);
int cmd_annotate(int argc, char** argv);
int cmd_view(int argc, char** argv);

}  // namespace motl::tools
