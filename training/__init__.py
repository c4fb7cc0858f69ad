"""Cadenza's training data: pose from video (MediaPipe) or motion files, paired with the feature
engine's frames, preprocessed as in Bogaers (2020) chapter 3. See training/README.md."""
