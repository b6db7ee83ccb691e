# perch_policy: filled in by its issue.
