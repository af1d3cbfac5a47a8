? [dataset, x]
: ds
stages:
  - stage: map.octomap
    {[a]: 1}: 2
