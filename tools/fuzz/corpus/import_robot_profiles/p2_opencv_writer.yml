%YAML:1.0
---
scan_line: [ 1., 0., 50., 2., 0., 51., 3, 0, 52 ]
# a comment
