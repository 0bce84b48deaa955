# The documentation site: `make docs` builds it into site/ with --strict.
site_name: attentional
site_description: >-
  The Attentional Agent with value maps (Kasderidis & Taylor): goals tree,
  attention indices, Q-learned value maps, GridWorld.
docs_dir: docs
site_dir: site
# The README is the home page (docs/hooks/readme_home.py); edits to it rebuild `mkdocs serve`.
hooks:
  - docs/hooks/readme_home.py
watch:
  - README.md
exclude_docs: |
  hooks/

theme:
  name: material
  font: false  # the system's fonts: the site fetches nothing from elsewhere
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - search.highlight
    - content.code.copy

plugins:
  - search

markdown_extensions:
  - tables
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

# --strict turns each of these warnings into a failed build.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Installing: install.md
  - Results:
      - "Fig. 3": fig3.md
      - "The paper's claims": claims.md
      - Forward models: forward-models.md
      - Other rules compared: comparison.md
      - "One overall policy: joint": joint.md
      - "Deep RL: PPO": ppo.md
      - "Where the competition decides": benchmark.md
      - "The full leaderboard": leaderboard.md
  - Using it:
      - The command line: cli.md
      - The replay: replay.md
      - Files and formats: files.md
      - Config keys: config-keys.md
      - Sweeps and Ray: sweeps.md
      - World families: families.md
      - The Python API: api.md
  - Inside:
      - How the code is laid out: architecture.md
      - Extending: extending.md
      - Performance: performance.md
      - The specification: SPEC.md
