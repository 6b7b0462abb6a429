site_name: naokit
site_description: Calibrate, tune and program NAO soccer robots - with a MuJoCo simulator built in
docs_dir: docs
site_dir: out/site
strict: true
theme:
  name: mkdocs
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
hooks:
  - docs/hooks/cli_reference.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  hooks/
nav:
  - Home: index.md
  - Quick start (simulator): quickstart.md
  - Venue guide (real NAO V6): venue-guide.md
  - Real NAO V6 over LoLA: robot.md
  - The calibration day: day.md
  - Areas:
      - Optimisers: optimize.md
      - Simulator: simulator.md
      - Realism (run-to-run variation): realism.md
      - Camera settings: camera-settings.md
      - Camera matrix: camera-matrix.md
      - Field models: field.md
      - Leg calibration: legs.md
      - Walking: walk.md
      - Path planning: plan.md
      - Behaviour and games: behavior.md
      - Falls, get-up, multi-robot world: getup-world.md
      - GameController and team messages: net.md
      - OpenServo: servo.md
      - Scale out (workers, Ray): scale-out.md
  - File formats: formats.md
  - Working on naokit: development.md
  - CLI reference: cli.md
