# perch_training: filled in by its issue.
