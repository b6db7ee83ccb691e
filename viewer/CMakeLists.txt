# perch_viewer: filled in by its issue.
