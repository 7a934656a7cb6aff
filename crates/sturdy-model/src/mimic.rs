//! `<mimic>` joints as dependent coordinates, as Pinocchio's mimic joints are: a joint that
//! follows another has no coordinate of its own, `q = multiplier · q_followed + offset`, and the
//! dynamics fold its motion into the followed joint's column (its motion subspace scaled by
//! the multiplier). A chain of mimics is composed down to a joint that follows none.

use crate::error::ModelWarning;
use crate::model::{Follows, Model};

/// Makes every joint of `model.mimics` follow its master: composes chains, renumbers the
/// remaining coordinates (followers share their master's indices) and gives followers their
/// motion-subspace slots past `nv`. A cycle of mimics stays independent, with a warning.
pub(crate) fn fold(model: &mut Model, warnings: &mut Vec<ModelWarning>) {
    let n = model.joints.len();
    let mut direct: Vec<Option<(usize, f64, f64)>> = vec![None; n];
    for m in &model.mimics {
        direct[m.joint] = Some((m.master, m.multiplier, m.offset));
    }
    for m in &model.mimics {
        let (mut master, mut multiplier, mut offset) = (m.master, m.multiplier, m.offset);
        let mut steps = 0;
        // q_j = k (k' q_m' + o') + o: compose while the master follows another.
        while let Some((next, k, o)) = direct[master] {
            offset += multiplier * o;
            multiplier *= k;
            master = next;
            steps += 1;
            if steps > n {
                break;
            }
        }
        if steps > n {
            warnings.push(ModelWarning::MimicIgnored {
                joint: model.joints[m.joint].name.clone(),
                master: model.joints[m.master].name.clone(),
                why: "the mimic joints follow each other in a cycle",
            });
            continue;
        }
        let joint = &mut model.joints[m.joint];
        joint.follows = Some(Follows {
            joint: master,
            multiplier,
            offset,
        });
        joint.actuated = false; // its torque is the followed joint's
    }
    // The coordinates of the joints that follow none, in body order; then the followers'.
    let (mut nq, mut nv) = (0, 0);
    for j in model.joints.iter_mut().filter(|j| j.follows.is_none()) {
        j.idx_q = nq;
        j.idx_v = nv;
        j.idx_s = nv;
        nq += j.nq();
        nv += j.nv();
    }
    let mut slot = nv;
    for i in 0..n {
        if let Some(f) = model.joints[i].follows {
            let (iq, iv) = (model.joints[f.joint].idx_q, model.joints[f.joint].idx_v);
            let j = &mut model.joints[i];
            j.idx_q = iq;
            j.idx_v = iv;
            j.idx_s = slot;
            slot += 1;
        }
    }
    model.nq = nq;
    model.nv = nv;
    model.set_followers();
    model.dof_body = model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.follows.is_none())
        .flat_map(|(i, j)| std::iter::repeat_n(i, j.nv()))
        .collect();
}
