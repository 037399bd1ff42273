"""``skinrender build-assets``: regenerate the bundled models."""

from __future__ import annotations


import click

from .main import main


@main.command("build-assets")
@click.argument("root", default="assets", metavar="[ROOT]")
@click.option("--only", multiple=True, help="Build only this model (repeatable).")
def build_assets_command(root, only):
    """Regenerate the bundled models under ROOT (default: assets)."""
    from ..build import build_assets, builders

    unknown = sorted(set(only) - set(builders()))
    if unknown:
        raise click.BadParameter(f"no builder for {', '.join(unknown)} (there are: "
                                 f"{', '.join(builders())})", param_hint="'--only'")
    for folder in build_assets(root, list(only) or None):
        click.echo(f"wrote {folder}")
