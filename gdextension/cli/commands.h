// cadenza-cli's commands, each given the arguments after its name; each returns the exit status
// (report.h).
#pragma once

namespace cadenza::cli {

// `features IN --out OUT ...`: the feature frames of IN, as .npy with its schema beside it, or CSV.
int features_command(int argc, char **argv);
// `gestures IN --out OUT.csv | --positions OUT.npy ...`: the node's gestures to IN, as its bake makes
// them. `program` is the path cadenza-cli was started as, from which the shipped model is found.
int gestures_command(const char *program, int argc, char **argv);
// `model MODEL.onnx FEATURES.npy --out JOINTS.npy`: a learned model's joints for a features file.
int model_command(int argc, char **argv);

} // namespace cadenza::cli
