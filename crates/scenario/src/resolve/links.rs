//! `[links]` and `[[links.override]]`: receiver-side impairments per directed link.

use control::links::{Delay, LinkId, LinkModel};

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::Links;
use crate::raw::{LinkKeys, RawDelay, RawLinks, S};

/// Resolves `[links]` for `n` agents. Every override inherits the keys it does not give from
/// `[links]`.
pub(crate) fn resolve(
    raw: Option<&S<RawLinks>>,
    n: usize,
    src: &Source,
) -> Result<Links, ScenarioError> {
    let Some(raw) = raw else {
        return Ok(Links {
            default: LinkModel::PERFECT,
            overrides: Vec::new(),
        });
    };
    let l = raw.get_ref();
    let default = model(&l.link_keys(), &LinkModel::PERFECT, src)?;
    let mut overrides: Vec<(LinkId, LinkModel)> = Vec::with_capacity(l.overrides.len());
    for o in &l.overrides {
        let r = o.get_ref();
        let from = check::agent_id(src, &r.from, n, "from")?;
        let to = check::agent_id(src, &r.to, n, "to")?;
        if from == to {
            return Err(src.error(
                r.to.span(),
                format!(
                    "from = to = {}: a link joins two different agents",
                    from + 1
                ),
            ));
        }
        let link = LinkId { from, to };
        if overrides.iter().any(|(l, _)| *l == link) {
            return Err(src.error(
                o.span(),
                format!(
                    "link {} → {} has two [[links.override]] entries: merge them into one",
                    from + 1,
                    to + 1
                ),
            ));
        }
        overrides.push((link, model(&r.link_keys(), &default, src)?));
    }
    Ok(Links { default, overrides })
}

/// A link model from the keys given, the rest taken from `base`.
fn model(keys: &LinkKeys, base: &LinkModel, src: &Source) -> Result<LinkModel, ScenarioError> {
    let dropout = match keys.dropout {
        Some(v) => check::probability(src, v, "dropout")?,
        None => base.dropout,
    };
    let delay = match keys.delay {
        Some(v) => delay(v, src)?,
        None => base.delay,
    };
    let jitter_secs = match keys.jitter {
        Some(v) => check::non_negative(src, v, "jitter", "the largest extra delay in seconds")?,
        None => base.jitter_secs,
    };
    let noise_std = match keys.noise {
        Some(v) => check::non_negative(
            src,
            v,
            "noise",
            "the standard deviation of the noise on received values",
        )?,
        None => base.noise_std,
    };
    Ok(LinkModel {
        dropout,
        delay,
        jitter_secs,
        noise_std,
    })
}

fn delay(v: &S<RawDelay>, src: &Source) -> Result<Delay, ScenarioError> {
    match v.get_ref() {
        RawDelay::Fixed(secs) => {
            let secs =
                check::non_negative(src, &S::new(v.span(), *secs), "delay", "a delay in seconds")?;
            Ok(Delay::Fixed { secs })
        }
        RawDelay::Range(r) => {
            let min_secs =
                check::non_negative(src, &r.min, "delay.min", "the smallest delay in seconds")?;
            let max_secs =
                check::non_negative(src, &r.max, "delay.max", "the largest delay in seconds")?;
            if max_secs < min_secs {
                return Err(src.error(
                    r.max.span(),
                    format!(
                        "delay.max = {max_secs} is below delay.min = {min_secs}: expected min ≤ max"
                    ),
                ));
            }
            Ok(Delay::Uniform { min_secs, max_secs })
        }
    }
}
