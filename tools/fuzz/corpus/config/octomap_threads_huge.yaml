dataset: ds
stages:
  - stage: profiles.load
  - stage: map.octomap
    resolution: 5 mm
    threads: 2000000000
