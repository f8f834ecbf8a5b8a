//! Parents and children (a campaign fanned out into its scenario jobs,
//! [`super::Backend::submit_family`]): what a change of a child's state does to its parent,
//! decided once here for every backend; each backend runs the statements of the step.

use serde_json::Value;

use super::jobs::JobState;

/// The message of a parent stored waiting for its children.
pub(crate) fn waiting_message(children: usize) -> String {
    format!("waiting for its {children} child jobs")
}

/// The message of a child cancelled because its parent ended.
pub(crate) const CANCELLED_WITH_PARENT: &str = "cancelled with its parent";

/// The message of a parent queued to join its children's results.
pub(crate) const JOINING: &str = "every child job succeeded; joining their results";

/// What the parent does after a child's state changed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ParentStep {
    /// Its progress follows (the child is queued again, running, or was just claimed).
    Progress,
    /// The child succeeded: the progress follows, and the parent is queued to join its
    /// children when none is left unfinished.
    Join,
    /// The child ended without a result: the parent ends the same way (with `error`, the
    /// child's error naming the child), its other children are cancelled.
    End {
        /// `failed` or `cancelled`.
        state: JobState,
        /// The parent's error (JSON text), for a failure.
        error: Option<String>,
        /// The parent's progress message.
        message: String,
    },
}

/// The step after child `child` reached `state` (with its stored `error`, if any).
pub(crate) fn parent_step(child: &str, state: JobState, error: Option<&str>) -> ParentStep {
    match state {
        JobState::Queued | JobState::Running => ParentStep::Progress,
        JobState::Succeeded => ParentStep::Join,
        JobState::Failed => {
            let mut e = error
                .and_then(|e| serde_json::from_str::<Value>(e).ok())
                .filter(Value::is_object)
                .unwrap_or_else(|| serde_json::json!({ "title": "child job failed" }));
            e["job_id"] = Value::String(child.to_string());
            ParentStep::End {
                state: JobState::Failed,
                error: Some(e.to_string()),
                message: format!("failed: its child job {child} failed"),
            }
        }
        JobState::Cancelled => ParentStep::End {
            state: JobState::Cancelled,
            error: None,
            message: format!("cancelled: its child job {child} was cancelled"),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_child_fails_its_parent_with_its_error_and_name() {
        let step = parent_step(
            "c1",
            JobState::Failed,
            Some(
                r#"{"title":"job failed","detail":"scenarios[2] (b1g25): diverged","kind":"failed"}"#,
            ),
        );
        let ParentStep::End { state, error, .. } = step else {
            panic!("{step:?}")
        };
        assert_eq!(state, JobState::Failed);
        let e: Value = serde_json::from_str(&error.unwrap()).unwrap();
        assert_eq!(e["detail"], "scenarios[2] (b1g25): diverged");
        assert_eq!(e["job_id"], "c1");
        // An unreadable error still names the child.
        let ParentStep::End { error, .. } = parent_step("c2", JobState::Failed, Some("oops"))
        else {
            panic!()
        };
        assert!(error.unwrap().contains("\"job_id\":\"c2\""));
    }

    #[test]
    fn the_other_states_move_progress_join_or_cancel() {
        assert_eq!(
            parent_step("c", JobState::Queued, None),
            ParentStep::Progress
        );
        assert_eq!(
            parent_step("c", JobState::Running, None),
            ParentStep::Progress
        );
        assert_eq!(
            parent_step("c", JobState::Succeeded, None),
            ParentStep::Join
        );
        assert!(matches!(
            parent_step("c", JobState::Cancelled, None),
            ParentStep::End {
                state: JobState::Cancelled,
                error: None,
                ..
            }
        ));
    }
}
