"""Campaigns: Monte Carlo draws and parameter sweeps over co-simulations, on Dask.

A scenario file (TOML, :mod:`fmikit.campaign.schema`) names a system, an experiment, base parameter values
``{instance: {name: value}}``, a metrics function and a campaign part (grids and random draws). The runner
(:mod:`fmikit.campaign.runner`) plans one run per grid point and draw, batches the runs onto Dask workers
(a LocalCluster by default, or any distributed scheduler), extracts each FMU once per worker process,
captures failures as table rows, writes one Parquet part per finished batch (a resumed campaign skips
them) and merges ``runs.parquet``, sorted by run index: the same scenario and seed give the same table bit
for bit whatever the number of workers. Nothing here knows any particular model; a tool registers named
systems (``system.name``) with a provider function.
"""
from .progress import Progress
from .runner import CampaignError, Tls, plan, require_campaign_extra, run_campaign
from .schema import OptionError, Scenario, ScenarioError, SystemSpec, load

__all__ = ["CampaignError", "OptionError", "Progress", "Scenario", "ScenarioError", "SystemSpec", "Tls",
           "load", "plan", "require_campaign_extra", "run_campaign"]
