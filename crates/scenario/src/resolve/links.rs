//! `[links]` and `[[links.override]]`: receiver-side impairments per directed link.

use control::links::{Delay, LinkId, LinkModel};

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::Links;
use crate::raw::{LinkKeys, NumberOr, RawDelay, RawLinks, S};
use crate::value::Given;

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
        let from = check::agent_id(src, &r.from, n, None)?;
        let to = check::agent_id(src, &r.to, n, None)?;
        if from == to {
            return Err(src.error(
                r.to.span(),
                format!("from = to = {from}: a link joins two different agents"),
            ));
        }
        let link = LinkId {
            from: from.index(),
            to: to.index(),
        };
        if overrides.iter().any(|(l, _)| *l == link) {
            return Err(src.error(
                o.span(),
                format!(
                    "link {from} → {to} has two [[links.override]] entries: merge them into one"
                ),
            ));
        }
        overrides.push((link, model(&r.link_keys(), &default, src)?));
    }
    Ok(Links { default, overrides })
}

/// A link model from the keys given, the rest taken from `base`.
fn model(keys: &LinkKeys, base: &LinkModel, src: &Source) -> Result<LinkModel, ScenarioError> {
    Ok(LinkModel {
        dropout: keys.dropout.value_or(base.dropout),
        delay: match keys.delay {
            Some(v) => delay(v, src)?,
            None => base.delay,
        },
        jitter_secs: keys.jitter.value_or(base.jitter_secs),
        noise_std: keys.noise.value_or(base.noise_std),
    })
}

fn delay(v: &S<RawDelay>, src: &Source) -> Result<Delay, ScenarioError> {
    match v.get_ref() {
        NumberOr::Number(secs) => Ok(Delay::Fixed { secs: secs.get() }),
        NumberOr::Other(r) => {
            let (min_secs, max_secs) = (r.min.get_ref().get(), r.max.get_ref().get());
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
