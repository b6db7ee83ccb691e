# perch_control: filled in by its issue.
