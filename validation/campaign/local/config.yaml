# Local profile: every core, resumable.
#   snakemake -s validation/campaign/Snakefile --profile validation/campaign/local
cores: all
rerun-incomplete: true
keep-going: true
printshellcmds: true
